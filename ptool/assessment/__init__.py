"""Assessing a new tool (paper, Section V): from an unsegmented cloud and its mass to a rating
and a grasp pose.

`assess` (our method: candidate segmentations, every p-tool scored by the task function, the
best kept, its pose in the task frame) and `scw` (the competing method, Schoeler & Woergoetter
2016, re-implemented: part signatures and a one-class SVM).
"""
