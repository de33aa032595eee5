# Each stage runs one notebook through `ptool notebook` (papermill, kernel python3, cwd = repo
# root), which writes reports/notebooks/<name>.ipynb and reports/html/<name>.html. Each stage
# declares the ptool modules its notebook imports, directly or not, and the notebook runner
# (tests/test_stage_deps.py checks it), so an edit re-runs only the stages that use it.
vars:
  - tasks: [hammering_nail, lifting_pancake, rolling_dough, cutting_lasagna, scooping_grains]

stages:
  datasets:
    cmd: ptool notebook 01_datasets
    deps:
      - notebooks/01_datasets.ipynb
      - data/labels      # the extra ToolWeb labels (load_labels reads them)
      - ptool/__init__.py
      - ptool/cpu.py
      - ptool/data/__init__.py
      - ptool/data/datasets.py
      - ptool/data/labels.py
      - ptool/errors.py
      - ptool/io.py
      - ptool/paths.py
      - ptool/pipeline/__init__.py
      - ptool/pipeline/params.py
      - ptool/pipeline/runner.py
      - ptool/progress.py
      - ptool/reporting/__init__.py
      - ptool/reporting/data_figures.py
      - ptool/reporting/style.py
      - ptool/tasks.py
      - ptool/data/manifests   # the pinned file lists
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
      - ptool/__init__.py
      - ptool/cpu.py
      - ptool/data/__init__.py
      - ptool/data/authors.py
      - ptool/data/labels.py
      - ptool/errors.py
      - ptool/geometry/__init__.py
      - ptool/geometry/extraction.py
      - ptool/geometry/fitting.py
      - ptool/geometry/ptool.py
      - ptool/geometry/superquadric.py
      - ptool/io.py
      - ptool/paths.py
      - ptool/pipeline/__init__.py
      - ptool/pipeline/params.py
      - ptool/pipeline/runner.py
      - ptool/reporting/__init__.py
      - ptool/reporting/ptool_figures.py
      - ptool/reporting/style.py
      - ptool/tasks.py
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
        - data/raw/toolweb/groundtruth_hammering_nail.csv    # people's ratings, for the
        - data/raw/toolweb/groundtruth_lifting_pancake.csv   # agreement figure
        - data/raw/toolweb/groundtruth_scooping_grains.csv
        - data/labels/toolweb_rolling_cutting_hand.csv
        - ptool/__init__.py
        - ptool/cpu.py
        - ptool/data/__init__.py
        - ptool/data/labels.py
        - ptool/errors.py
        - ptool/geometry/__init__.py
        - ptool/geometry/ptool.py
        - ptool/geometry/superquadric.py
        - ptool/io.py
        - ptool/paths.py
        - ptool/pipeline/__init__.py
        - ptool/pipeline/params.py
        - ptool/pipeline/runner.py
        - ptool/progress.py
        - ptool/reporting/__init__.py
        - ptool/reporting/scenes.py
        - ptool/reporting/sim_figures.py
        - ptool/reporting/style.py
        - ptool/sim
        - ptool/sources.py
        - ptool/tasks.py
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
      - ptool/__init__.py
      - ptool/cpu.py
      - ptool/data/__init__.py
      - ptool/data/kinect.py
      - ptool/data/labels.py
      - ptool/data/testsets.py
      - ptool/errors.py
      - ptool/io.py
      - ptool/paths.py
      - ptool/pipeline/__init__.py
      - ptool/pipeline/params.py
      - ptool/pipeline/runner.py
      - ptool/progress.py
      - ptool/reporting/__init__.py
      - ptool/reporting/testset_figures.py
      - ptool/tasks.py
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
      - ptool/__init__.py
      - ptool/cpu.py
      - ptool/errors.py
      - ptool/geometry/__init__.py
      - ptool/geometry/ptool.py
      - ptool/geometry/superquadric.py
      - ptool/io.py
      - ptool/learning/__init__.py
      - ptool/learning/augment.py
      - ptool/paths.py
      - ptool/pipeline/__init__.py
      - ptool/pipeline/params.py
      - ptool/pipeline/runner.py
      - ptool/reporting/__init__.py
      - ptool/reporting/augment_figures.py
      - ptool/reporting/style.py
    params:
      - augment
    outs:
      - data/augment
      - reports/notebooks/05_augment.ipynb:
          cache: false
      - reports/html/05_augment.html:
          cache: false

  candidates:
    cmd: ptool notebook 09_candidates
    deps:
      - notebooks/09_candidates.ipynb
      - data/raw
      - data/labels      # the extra ToolWeb labels (load_labels reads them)
      - ptool/__init__.py
      - ptool/cpu.py
      - ptool/assessment/__init__.py
      - ptool/assessment/candidates.py
      - ptool/assessment/completion.py
      - ptool/assessment/scw.py
      - ptool/data/__init__.py
      - ptool/data/labels.py
      - ptool/errors.py
      - ptool/evaluation/__init__.py
      - ptool/evaluation/scans.py
      - ptool/geometry
      - ptool/io.py
      - ptool/paths.py
      - ptool/pipeline/__init__.py
      - ptool/pipeline/params.py
      - ptool/pipeline/runner.py
      - ptool/progress.py
      - ptool/tasks.py
    params:
      - candidates
    outs:
      - data/candidates
      - reports/notebooks/09_candidates.ipynb:
          cache: false
      - reports/html/09_candidates.html:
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
        - data/candidates/toolweb.parquet   # the chain's thresholds
        - ptool/__init__.py
        - ptool/cpu.py
        - ptool/assessment/__init__.py
        - ptool/assessment/choice.py
        - ptool/data/__init__.py
        - ptool/data/labels.py
        - ptool/errors.py
        - ptool/geometry/__init__.py
        - ptool/geometry/ptool.py
        - ptool/geometry/superquadric.py
        - ptool/io.py
        - ptool/learning/__init__.py
        - ptool/learning/balance.py
        - ptool/learning/calibration.py
        - ptool/learning/gp.py
        - ptool/learning/model_files.py
        - ptool/learning/stage.py
        - ptool/paths.py
        - ptool/pipeline/__init__.py
        - ptool/pipeline/params.py
        - ptool/pipeline/runner.py
        - ptool/progress.py
        - ptool/reporting/__init__.py
        - ptool/reporting/learning_figures.py
        - ptool/reporting/style.py
        - ptool/sim
        - ptool/sources.py
        - ptool/tasks.py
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

  kinect_candidates:
    # ToolWeb's meshes scanned with a simulated Kinect, then assessed as test scans: the
    # validate stage rates held-out tools from them too (training data; no test set is read)
    cmd: ptool notebook 10_kinect_candidates
    deps:
      - notebooks/10_kinect_candidates.ipynb
      - data/raw
      - data/labels      # the extra ToolWeb labels (load_labels reads them)
      - data/candidates/toolweb.parquet   # the clean clouds' candidate counts, for comparison
      - ptool/__init__.py
      - ptool/cpu.py
      - ptool/assessment/__init__.py
      - ptool/assessment/candidates.py
      - ptool/assessment/completion.py
      - ptool/assessment/scw.py
      - ptool/data/__init__.py
      - ptool/data/kinect.py
      - ptool/data/labels.py
      - ptool/data/toolweb_kinect.py
      - ptool/errors.py
      - ptool/evaluation/__init__.py
      - ptool/evaluation/scans.py
      - ptool/geometry
      - ptool/io.py
      - ptool/paths.py
      - ptool/pipeline/__init__.py
      - ptool/pipeline/params.py
      - ptool/pipeline/runner.py
      - ptool/progress.py
      - ptool/reporting/__init__.py
      - ptool/reporting/testset_figures.py
      - ptool/tasks.py
    params:
      - kinect_candidates
    outs:
      - data/kinect_candidates
      - reports/notebooks/10_kinect_candidates.ipynb:
          cache: false
      - reports/html/10_kinect_candidates.html:
          cache: false

  validate:
    cmd: ptool notebook 08_validate
    deps:
      - notebooks/08_validate.ipynb
      - data/raw
      - data/labels
      - data/ptools/toolweb.parquet
      - data/augment/toolweb_augmented.parquet
      - data/sim/hammering_nail.parquet
      - data/sim/lifting_pancake.parquet
      - data/sim/rolling_dough.parquet
      - data/sim/cutting_lasagna.parquet
      - data/sim/scooping_grains.parquet
      - data/learning/hammering_nail
      - data/learning/lifting_pancake
      - data/learning/rolling_dough
      - data/learning/cutting_lasagna
      - data/learning/scooping_grains
      - data/candidates
      - data/kinect_candidates
      - ptool/__init__.py
      - ptool/cpu.py
      - ptool/assessment
      - ptool/data/__init__.py
      - ptool/data/labels.py
      - ptool/errors.py
      - ptool/evaluation/__init__.py
      - ptool/evaluation/margins.py
      - ptool/evaluation/rating.py
      - ptool/evaluation/scans.py
      - ptool/evaluation/tables.py
      - ptool/evaluation/validation.py
      - ptool/geometry
      - ptool/io.py
      - ptool/learning/__init__.py
      - ptool/learning/balance.py
      - ptool/learning/calibration.py
      - ptool/learning/gp.py
      - ptool/learning/model_files.py
      - ptool/learning/stage.py
      - ptool/paths.py
      - ptool/pipeline/__init__.py
      - ptool/pipeline/params.py
      - ptool/pipeline/runner.py
      - ptool/progress.py
      - ptool/reporting/__init__.py
      - ptool/reporting/validation_figures.py
      - ptool/sim
      - ptool/sources.py
      - ptool/tasks.py
    params:
      - validate
      - learning
    outs:
      - data/validation/checks
      - reports/validation/ratings.csv:
          cache: false
      - reports/validation/folds.csv:
          cache: false
      - reports/validation/summary.csv:
          cache: false
      - reports/validation/accuracy_by_rating.csv:
          cache: false
      - reports/validation/margins.csv:
          cache: false
      - reports/validation/ratings_kinect.csv:
          cache: false
      - reports/validation/folds_kinect.csv:
          cache: false
      - reports/validation/summary_kinect.csv:
          cache: false
      - reports/validation/accuracy_by_rating_kinect.csv:
          cache: false
      - reports/validation/margins_kinect.csv:
          cache: false
      - reports/validation/calibration_hammering_nail.csv:
          cache: false
      - reports/validation/calibration_lifting_pancake.csv:
          cache: false
      - reports/validation/calibration_rolling_dough.csv:
          cache: false
      - reports/validation/calibration_cutting_lasagna.csv:
          cache: false
      - reports/validation/calibration_scooping_grains.csv:
          cache: false
      - reports/notebooks/08_validate.ipynb:
          cache: false
      - reports/html/08_validate.html:
          cache: false
    metrics:                 # pooled Metric 1 over the folds, beside the test sets'
      - reports/validation/metrics.json:
          cache: false

  evaluate:
    # The index page links every stage's report, listed from dvc.yaml (ptool.pipeline.stages);
    # DVC refuses dvc.yaml as a dependency, and no table or figure depends on it.
    cmd: ptool notebook 07_evaluate
    deps:
      - notebooks/07_evaluate.ipynb
      - data/raw
      - data/testsets
      - data/labels
      - data/candidates/scw_auto.npz
      - data/candidates/toolweb.parquet   # load_scans reads both
      - models
      - ptool/__init__.py
      - ptool/cpu.py
      - ptool/assessment
      - ptool/data/__init__.py
      - ptool/data/labels.py
      - ptool/errors.py
      - ptool/evaluation/__init__.py
      - ptool/evaluation/margins.py
      - ptool/evaluation/rating.py
      - ptool/evaluation/scans.py
      - ptool/evaluation/tables.py
      - ptool/geometry
      - ptool/io.py
      - ptool/learning/__init__.py
      - ptool/learning/calibration.py
      - ptool/learning/gp.py
      - ptool/learning/model_files.py
      - ptool/paths.py
      - ptool/pipeline
      - ptool/progress.py
      - ptool/reporting/__init__.py
      - ptool/reporting/evaluation_figures.py
      - ptool/reporting/index_page.py
      - ptool/reporting/style.py
      - ptool/sim/__init__.py
      - ptool/sim/cutting.py
      - ptool/sim/hammering.py
      - ptool/sim/lifting.py
      - ptool/sim/placement.py
      - ptool/sim/rolling.py
      - ptool/sim/run.py
      - ptool/sim/scooping.py
      - ptool/sim/tool_body.py
      - ptool/sim/world.py
      - ptool/tasks.py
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
    metrics:                 # the headline figures, one small file per test set
      - reports/metrics/toolartec.json:
          cache: false
      - reports/metrics/smallartec.json:
          cache: false
      - reports/metrics/toolkinect.json:
          cache: false

# `dvc plots show` draws these (HTML under dvc_plots/).
plots:
  - confusion, ours (ToolArtec, paper four tasks):
      template: confusion
      x: ours
      y:
        reports/tables/confusion_toolartec.csv: truth
  - confusion, ScW (ToolArtec, paper four tasks):
      template: confusion
      x: scw
      y:
        reports/tables/confusion_toolartec.csv: truth
  - calibration (each ToolWeb tool's best simulated value against its label):
      template: scatter
      x: best_value
      y:
        reports/validation/calibration_hammering_nail.csv: label
        reports/validation/calibration_lifting_pancake.csv: label
        reports/validation/calibration_rolling_dough.csv: label
        reports/validation/calibration_cutting_lasagna.csv: label
        reports/validation/calibration_scooping_grains.csv: label
