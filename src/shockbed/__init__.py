"""shockbed: weak shock waves filtering through rigid granular layers.

A replication of the 1997 paper "Gas filtration during the
impact of weak shock waves on granular layers", Int. J. Multiphase Flow (1997).
"""

__version__ = "0.1.0"
