"""Trial and helper scripts, each run as ``python -m scripts.<name>``."""
import ptool  # noqa: F401  before any script loads numpy: pins its CPU kernels (ptool.cpu)
