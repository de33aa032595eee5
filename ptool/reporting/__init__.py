"""What people look at: every figure, with one palette (`style`), and the index page.

One module of figures per stage (`data_figures`, `ptool_figures`, `sim_figures` and `scenes`,
`testset_figures`, `augment_figures`, `learning_figures`, `evaluation_figures`), so that a
change to one stage's figures re-runs that stage alone; `index_page` writes
``reports/html/index.html``.
"""
