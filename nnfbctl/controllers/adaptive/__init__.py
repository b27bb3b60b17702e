"""Adaptive laws: Slotine-Li (LIP), Craig's adaptive computed torque, modeling error."""
