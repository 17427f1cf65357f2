"""The edge to the outside world for inputs: reading, validating and building machine and task
files. The only package that reads files or knows field paths (``actuators[0].bore``)."""
