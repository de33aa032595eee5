stages:
  datasets:
    cmd: ptool notebook 01_datasets
    deps:
      - notebooks/01_datasets.ipynb
      - ptool/datasets.py
      - ptool/manifests
      - ptool/io.py
      - ptool/labels.py
      - ptool/figures.py
      - ptool/notebook.py
    params:
      - datasets
    outs:
      - data/raw
      - reports/notebooks/01_datasets.ipynb:
          cache: false
      - reports/html/01_datasets.html:
          cache: false
