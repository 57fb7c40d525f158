"""The validation registry (``swingbullet validate``); the checks live in :mod:`swingbullet.validation`."""

from .validation import CHECKS, Check, CheckResult, Row, run_check, run_checks, select

__all__ = ["CHECKS", "Check", "CheckResult", "Row", "run_check", "run_checks", "select"]
