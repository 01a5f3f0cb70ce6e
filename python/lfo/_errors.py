"""lfo's exceptions: one hierarchy, the tools' one-line messages.

Every error lfo raises on bad input is an :class:`lfo.Error`; its subclasses say what was wrong
and also derive from the built-in exception a Python user would catch (``ValueError`` for a bad
value). The command-line tools exit with status 2 on the same errors.
"""


class Error(Exception):
    """Base class of every lfo error."""


class ConfigError(Error, ValueError):
    """A config file, a ``set`` override or a key set by name: the message names the key and the
    allowed range (``lfo-sim check`` gives the same line)."""


class CheckpointError(Error):
    """A checkpoint or final state that cannot be used (missing, corrupt, another config)."""


class InputError(Error, ValueError):
    """A folder or file that is not what it should be (not a run, an unfinished ensemble, …), or
    an argument out of range."""


class SweepSpecError(Error, ValueError):
    """A sweep spec (docs/sweeps.md): the message names the entry and what is allowed."""


class RunError(Error, RuntimeError):
    """A run that did not finish (a runtime failure: a full disk, out of memory, …); the message
    names its folder and how to continue it."""
