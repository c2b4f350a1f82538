"""wxops: the command line, configuration and scheduler that wire weather, operability, activities and reports."""

__version__ = "0.1.0"
