"""The browser dashboard (``gearbox_dashboard``): see :mod:`.app`."""
