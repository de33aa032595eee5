"""Geometry (paper, Sections III-A/B): the shapes of tools and their p-tool abstraction.

`superquadric` (superquadric and superparaboloid parts: surfaces, meshes, samples), `fitting`
(fit one part to a segment's points), `segmentation` (automatic part segmentation of an
unsegmented cloud), `extraction` (every p-tool of a segmented cloud: ordered segment pairs and
the action part's 90-degree re-orientations) and `ptool` (the one `PTool`, its 21-number
layout `VECTOR_NAMES`, its bounds and the part kinds). Depends only on the core.
"""
