# Each stage runs one notebook through `ptool notebook` (papermill, kernel python3, cwd = repo
# root), which writes reports/notebooks/<name>.ipynb and reports/html/<name>.html. Every stage
# depends on the whole ptool package: importing any module imports all of it.
vars:
  - tasks: [hammering_nail, lifting_pancake, rolling_dough, cutting_lasagna, scooping_grains]

stages:
  datasets:
    cmd: ptool notebook 01_datasets
    deps:
      - notebooks/01_datasets.ipynb
      - data/labels      # the extra ToolWeb labels (load_labels reads them)
      - ptool            # the package (ptool/__init__ imports all of it)
    params:
      - datasets
    outs:
      - data/raw
      - reports/notebooks/01_datasets.ipynb:
          cache: false
      - reports/html/01_datasets.html:
          cache: false

  ptools:
    cmd: ptool notebook 02_ptools
    deps:
      - notebooks/02_ptools.ipynb
      - data/labels      # the extra ToolWeb labels (load_labels reads them)
      - data/raw
      - ptool            # the package (ptool/__init__ imports all of it)
    params:
      - ptools
    outs:
      - data/ptools
      - reports/notebooks/02_ptools.ipynb:
          cache: false
      - reports/html/02_ptools.html:
          cache: false

  simulate:
    foreach: ${tasks}
    do:
      cmd: ptool notebook 03_simulate -p task ${item} --report-name 03_simulate_${item}
      deps:
        - notebooks/03_simulate.ipynb
        - data/ptools/toolweb.parquet
        - ptool            # the package (ptool/__init__ imports all of it)
      params:
        - simulate
      outs:
        - data/sim/${item}:
            persist: true        # finished chunks survive an interrupted run: it resumes
        - data/sim/${item}.parquet
        - reports/notebooks/03_simulate_${item}.ipynb:
            cache: false
        - reports/html/03_simulate_${item}.html:
            cache: false

  testsets:
    cmd: ptool notebook 04_testsets
    deps:
      - notebooks/04_testsets.ipynb
      - data/labels      # the extra ToolWeb labels (load_labels reads them)
      - data/raw
      - ptool            # the package (ptool/__init__ imports all of it)
    params:
      - testsets
    outs:
      - data/testsets
      - reports/notebooks/04_testsets.ipynb:
          cache: false
      - reports/html/04_testsets.html:
          cache: false

  augment:
    cmd: ptool notebook 05_augment
    deps:
      - notebooks/05_augment.ipynb
      - data/ptools/toolweb.parquet
      - ptool            # the package (ptool/__init__ imports all of it)
    params:
      - augment
    outs:
      - data/augment
      - reports/notebooks/05_augment.ipynb:
          cache: false
      - reports/html/05_augment.html:
          cache: false

  learning:
    foreach: ${tasks}
    do:
      cmd: ptool notebook 06_learning -p task ${item} --report-name 06_learning_${item}
      deps:
        - notebooks/06_learning.ipynb
        - data/raw
        - data/labels
        - data/ptools/toolweb.parquet
        - data/sim/${item}.parquet
        - data/augment/toolweb_augmented.parquet
        - ptool            # the package (ptool/__init__ imports all of it)
      params:
        - learning
        - simulate
      outs:
        - data/learning/${item}:
            persist: true        # simulation chunks survive an interrupted run: it resumes
        - models/${item}.npz:
            cache: false
        - models/${item}.json:
            cache: false
        - reports/learning/${item}.json:
            cache: false
        - reports/notebooks/06_learning_${item}.ipynb:
            cache: false
        - reports/html/06_learning_${item}.html:
            cache: false

  evaluate:
    cmd: ptool notebook 07_evaluate
    deps:
      - notebooks/07_evaluate.ipynb
      - data/raw
      - data/testsets
      - data/labels
      - models
      - ptool            # the package (ptool/__init__ imports all of it)
    params:
      - evaluate
    outs:
      - reports/tables:
          cache: false
      - reports/html/index.html:
          cache: false
      - reports/html/plotly.min.js:
          cache: false
      - reports/notebooks/07_evaluate.ipynb:
          cache: false
      - reports/html/07_evaluate.html:
          cache: false
    metrics:
      - reports/metrics.json:
          cache: false
