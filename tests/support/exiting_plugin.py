"""A plugin module that ends the process when it is imported (plugins=[support.exiting_plugin])."""

import sys

sys.exit(0)
