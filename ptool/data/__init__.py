"""The data the system learns from and is tested on.

`datasets` (ToolWeb and ToolArtec at pinned commits, verified file by file), `labels` (every
hand rating as one table), `authors` (readers of the authors' own files: their p-tools and
Gazebo runs), `testsets` (ToolArtec, SmallArtec and ToolKinect), `kinect` (the simulated Kinect
scan) and `ingest` (a web model turned into a segmented, metric cloud, paper Section III-A).
Depends only on `ptool.geometry` and the core.
"""
