"""Errors raised by slipstep: the C++ library's field errors, with the field and the rule."""


class FieldError(ValueError):
    """A request or document broke a rule of the contract (docs/INTERFACE.md).

    ``field`` is the JSON path of the offending field (``"apex.vx"``, ``"slip.mass"``),
    ``rule`` the rule it broke (``"must be in (0, 100] m/s"``); ``str(e)`` is ``"field: rule"``,
    the message the CLI and the service give.
    """

    def __init__(self, message, field, rule):
        super().__init__(message)
        self.field = field
        self.rule = rule
