"""Bridges from ibjps to other robotics tools. Each submodule imports its tool lazily, so ``import ibjps``
never needs them:

* :mod:`ibjps.integrations.irsim`: drive an IR-SIM (``ir-sim``) world's differential robot with
  :class:`ibjps.local.Navigator` (``pip install 'ibjps[irsim]'``).
"""
