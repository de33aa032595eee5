"""Evaluation (paper, Section VI): every method on the test tools, and Tables I-III.

`rating` (ratings of each test tool by ours, ScW and the constant rating) and `tables`
(Metric 1 per dataset and task, accuracy per rating, beside the paper's figures; the headline
metrics).
"""
