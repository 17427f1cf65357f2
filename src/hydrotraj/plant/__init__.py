"""The machine as built once: chain, couplings, actuator geometry (:class:`Plant`), and the
numbers a study varies (:class:`Params`)."""
