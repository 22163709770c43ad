"""Package data: the bundled maps (``*.map``, ``bundled.json``) read by :mod:`ibjps.maps`, and the script
``make_bundled.py`` that regenerates them."""
