# The tiny profile `make test` runs end to end (tests/test_e2e.py): a few tools, tens of p-tools.
datasets:
  # Local mirror of the upstream datasets (gzip copies + SHA256SUMS), relative to the repo root.
  # $PTOOL_DATASETS_MIRROR overrides it; when neither exists, files are downloaded over HTTPS.
  mirror: ../shared/datasets
  out_dir: data/raw
  sources:
    - name: toolweb
      repo: pauloabelha/ToolWeb
      commit: edee3a3592eac87e79ed6407bd4d33b4d682febf
    - name: toolartec
      repo: pauloabelha/ToolArtec
      commit: 35b87d527962769a3e3d3da8e48e9f948f00ba67
  clouds: ["hammer_1_*", "spatula_1_*", "mug_1_*", "rollingpin_1_*", "kitchenknife_1_*", "bowl_1_*", "tablefork_2_*", "ladle_1_*", "woodenspoon2_*", "knifekitchen2_*"]
  gallery_points: 1500

ingest:
  # Size range [min, max] of each tool category's longest extent, metres (the authors' maximum
  # sizes for hammer, frying pan, mug, rolling pin and spatula; the rest from ToolWeb's models).
  category_size_m:
    hammer: [0.2, 0.4]
    frying_pan: [0.3, 0.5]
    mug: [0.08, 0.15]
    rolling_pin: [0.25, 0.4]
    spatula: [0.2, 0.3]
    knife: [0.15, 0.45]
    spoon: [0.1, 0.3]
    fork: [0.12, 0.3]
    ladle: [0.12, 0.4]
    bottle: [0.15, 0.45]
    bowl: [0.1, 0.3]
    pen: [0.1, 0.2]
    chopstick: [0.18, 0.3]
    plate: [0.15, 0.5]
    skillet: [0.3, 0.5]
    squeegee: [0.15, 0.5]
    mallet: [0.25, 0.45]
    meshspatula: [0.25, 0.4]

ptools:
  raw_dir: data/raw/toolweb
  out: data/ptools/toolweb.parquet
  clouds: ["*"]            # glob patterns of the ToolWeb clouds to use
  seed: 0
  workers: 2
  figure_clouds: 4

simulate:
  ptools_file: data/ptools/toolweb.parquet
  out_dir: data/sim
  max_ptools: 40
  trials: 1
  chunk_size: 8
  scheduler: null          # null: a local Dask cluster; "tcp://host:8786": an existing cluster
  workers: 2
  seed: 0
  on_invalid: fail
  scenes: 1
  toolweb_dir: data/raw/toolweb   # people's ratings: ToolWeb's own files ...
  labels_dir: data/labels          # ... and our hand labels (the agreement figure)

testsets:
  raw_dir: data/raw
  out_dir: data/testsets
  toolartec_tools: null    # every ToolArtec scan fetched
  # SmallArtec: 13 ToolArtec tools, chosen once (covering every rating of every task that the
  # available scans hold); ToolKinect is their simulated Kinect v2 scan.
  smallartec_tools: [knifekitchen2_artec, woodenspoon2_artec]
  kinect: {}               # options of ptool.kinect.simulate_kinect_scan (defaults: Kinect v2)
  kinect_seed: 0
  figure_tools: [knifekitchen2_artec]

augment:
  ptools: data/ptools/toolweb.parquet
  out: data/augment/toolweb_augmented.parquet
  samples_per_pair: 10
  neighbours: 1
  close_factor: 1.0
  seed: 0

candidates:
  # Every labelled ToolWeb cloud assessed as a test scan (given segments ignored): the learning
  # stage calibrates its thresholds on the chosen candidates, the validate stage rates from them.
  raw_dir: data/raw
  out_dir: data/candidates
  workers: 2
  seed: 0

kinect_candidates:
  # Every labelled ToolWeb mesh scanned with a simulated Kinect v2, as ToolKinect's meshes are,
  # then assessed as a test scan (ptool.data.toolweb_kinect): the validate stage also rates the
  # held-out tools from these scans, so the loop sees the gap between web models and scans.
  raw_dir: data/raw
  web_candidates_dir: data/candidates   # the clean clouds' candidates, for comparison
  out_dir: data/kinect_candidates
  kinect: {}               # options of ptool.data.kinect.simulate_kinect_scan (defaults: Kinect v2)
  workers: 2
  seed: 0
  figure_tools: [spatula_1_3dwh, kitchenknife_1_3dwh, chopstick_1_3dwh]

learning:
  ptools: data/ptools/toolweb.parquet
  toolweb_sim_dir: data/sim
  augmented: data/augment/toolweb_augmented.parquet
  candidates_dir: data/candidates   # the ToolWeb clouds' candidates: the chain's thresholds
  out_dir: data/learning
  models_dir: models
  first_size: 32
  fit_size: 200
  balanced_size: 24
  tolerance: 0.05
  threshold_steps: 100
  # Per task, how many of a tool's candidates the task function ranks highest are simulated
  # (trial 0); the best rates the tool and is how it is held (our addition,
  # ptool.assessment.choice; 0: the task function's first choice and value, the paper's rule).
  # Chosen on the validate stage's folds, ToolWeb only, from k = 0, 1, 2, 3, 5 (at most 5 so
  # that an assessment stays quick): the best mean over two splits (python -m
  # scripts.check_trials, reports/validation/trials_check_seed*.csv).
  check_candidates: {hammering_nail: 0, lifting_pancake: 0, rolling_dough: 5,
                     cutting_lasagna: 5, scooping_grains: 1}
  # Per task, the runs the chosen candidate is valued by (their mean; 1: trial 0 alone).
  check_trials: {hammering_nail: 1, lifting_pancake: 1, rolling_dough: 3,
                 cutting_lasagna: 1, scooping_grains: 1}
  trials: 1
  seed: 0
  gp:
    n_restarts: 0
    max_iter: 50
    warm_start_size: 1000
    n_threads: 1           # BLAS threads; 1 stays fast when other work shares the cores
  # as params.yaml: the per-task length-scale floor (standard deviations of each input)
  length_scale_floor: {hammering_nail: 3.0, lifting_pancake: 0.01, rolling_dough: 3.0,
                       cutting_lasagna: 3.0, scooping_grains: 0.01}

validate:
  # Grouped K-fold cross-validation over ToolWeb (folds by category): the development loop.
  raw_dir: data/raw
  ptools: data/ptools/toolweb.parquet
  augmented: data/augment/toolweb_augmented.parquet
  sim_dir: data/sim
  learning_dir: data/learning
  candidates_dir: data/candidates
  kinect_candidates_dir: data/kinect_candidates   # the same tools' simulated Kinect scans
  # Every check the folds ran, one file per task and kind of cloud (web, kinect), so that a
  # trial on the same folds re-simulates none of them (ptool.learning.stage.load_checks).
  checks_dir: data/validation/checks
  tasks: [hammering_nail, lifting_pancake, rolling_dough, cutting_lasagna, scooping_grains]
  folds: 3
  scw_ideal_tools: 15
  scw_nu: 0.2
  random_draws: 2000
  margin_draws: 10000     # bootstrap draws of each margin's interval (ptool.evaluation.margins)
  workers: 2             # processes the chosen candidates' checks run in
  seed: 0

evaluate:
  testsets: [toolartec, smallartec, toolkinect]
  testsets_dir: data/testsets
  models_dir: models
  candidates_dir: data/candidates
  tasks: [hammering_nail, lifting_pancake, rolling_dough, cutting_lasagna, scooping_grains]
  use_given_segments: false
  scw_ideal_tools: 15
  scw_nu: 0.2
  random_draws: 2000
  margin_draws: 10000     # bootstrap draws of each margin's interval (ptool.evaluation.margins)
  interactive_views: 1
  workers: 2
  seed: 0
