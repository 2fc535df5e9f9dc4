"""noisevo: simulation and test bench for the noise models of feature-based stereo visual odometry.

simulate(), estimate(), sweep(), options(), parse_configuration(), two_view_residuals(), pair_errors() and describe() come
from the compiled extension (the command line's own code); testing holds
the known-answer checks for any estimator (docs/python.md).
"""
from ._noisevo import (describe, estimate, options, pair_errors, parse_configuration, simulate, sweep,  # noqa: F401
                       two_view_residuals)
from . import testing  # noqa: F401
