"""Evaluation (paper, Section VI): every method on the test tools, Tables I-III, and the
ToolWeb cross-validation every choice is made on.

`rating` (ratings of each test tool by ours, ScW and the constant rating), `tables` (Metric 1
per dataset and task, accuracy per rating, beside the paper's figures; the headline metrics)
and `validation` (grouped K-fold cross-validation on ToolWeb with the signal budget; our
addition).
"""
