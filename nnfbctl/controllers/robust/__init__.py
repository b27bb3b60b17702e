"""Robust laws: the robust controller and adaptive plus robust."""
