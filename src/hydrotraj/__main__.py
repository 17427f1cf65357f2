"""``python -m hydrotraj`` is the ``hydrotraj`` command."""

from hydrotraj.cli import main

main()
