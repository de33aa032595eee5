"""The one palette and the shared view of every figure (matplotlib, PLY colours, HTML).

Parts of a tool are drawn as in the paper's Fig. 1: grasp red, action green, unused grey.
"""
import numpy as np

#: (3, 3) uint8 RGB of unused (0), grasp (1) and action (2) points (`Assessment.part_labels`).
PART_RGB8 = np.array([[170, 170, 170], [220, 30, 30], [30, 180, 30]], dtype=np.uint8)
#: The same as matplotlib colours in [0, 1] and as HTML hex strings.
PART_RGB = PART_RGB8 / 255.0
PART_HEX = np.array(["#%02x%02x%02x" % tuple(c) for c in PART_RGB8])
SEGMENT_CMAP = "tab10"          # segments of a cloud, by id modulo 10
NEUTRAL_COLOUR = "0.5"          # points without a segment
REFERENCE_COLOUR = "0.4"        # the authors' figures beside ours
VALUE_COLOUR = "tab:blue"       # values, histograms
SECOND_COLOUR = "tab:orange"    # a second series beside the first
THRESHOLD_COLOUR = "tab:red"    # thresholds; our figures beside the authors'


def principal_view(points: np.ndarray) -> np.ndarray:
    """Project (n, 3) points onto their two main principal axes: (n, 2), long axis first."""
    centred = points - points.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    view = centred @ vt[:2].T
    signs = np.sign(np.sum(view ** 3, axis=0))  # fix each axis's sign by the skew of the data
    return view * np.where(signs == 0, 1, signs)
