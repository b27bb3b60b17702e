"""Fuzzy logic systems shared by the fuzzy controllers: membership functions
(:mod:`.membership`), the rule grid with its normalized basis (:mod:`.rules`) and the tuning
law of a fuzzy system with tuned membership functions (:mod:`.tuning`)."""
