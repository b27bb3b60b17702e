"""Actuators: what lies between a controller's command and the plant's input (CATALOG 1.8)."""
