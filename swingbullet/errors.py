"""Exceptions that reach the user as one clear line (exit code 2)."""


class UserError(Exception):
    """Bad input: a message that says what is wrong and what to do."""


class SimulationBlowup(RuntimeError):
    """The physics produced NaN/inf or a constraint came apart."""


class EpisodeStopped(Exception):
    """The user asked a running episode to stop (``q`` in the GUI); what was recorded is kept."""
