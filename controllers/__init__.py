"""The mathematics of the controllers and adaptive laws (numpy, numba; no I/O).

Importing it keys numba's cache to the compiled sources (:mod:`controllers.compiled_cache`).
"""

from controllers.compiled_cache import key_numba_cache

key_numba_cache()
