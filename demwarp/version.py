"""demwarp's version, in a module of its own so that modules which record it need not import the package."""

__version__ = "0.1.0"
