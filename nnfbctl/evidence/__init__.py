"""Documentation support: the sources' claims as declarations and their runs, ``make figures``
(the gallery) and ``make bench``."""
