# One section per pipeline stage; units in key names. tests/params.smoke.yaml is the tiny profile.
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
  clouds: ["*"]          # glob patterns of the .ply clouds to fetch (other files always come)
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
  max_ptools: null         # null: every ToolWeb p-tool
  trials: 3
  chunk_size: 50
  scheduler: null          # null: a local Dask cluster; "tcp://host:8786": an existing cluster
  workers: 2
  seed: 0
  on_invalid: fail
  scenes: 3
  toolweb_dir: data/raw/toolweb   # people's ratings: ToolWeb's own files ...
  labels_dir: data/labels          # ... and our hand labels (the agreement figure)

testsets:
  raw_dir: data/raw
  out_dir: data/testsets
  # ToolArtec: the 22 scans the shared mirror holds (upstream has 50), listed so that the
  # tables stay the same when the scans come from upstream; null: every scan present.
  toolartec_tools: [adjustablespanner_artec, bottleopener_artec, can_artec, chopstick_artec,
                    forkbig_artec, knifechinese2_artec, knifekitchen2_artec,
                    knifekitchen3_artec, measurecupsmall_artec, pencil_artec, ricespoon_artec,
                    scissors_artec, scissorsbig_artec, siliconespoon_artec,
                    smallwoodenspoon_artec, spatulaplasticgap_artec, spatulawoodgap1_artec,
                    spatulawoodgap2_artec, spoonmetalplastic_artec, woodenspatula_artec,
                    woodenspoon2_artec, woodenspoon3_artec]
  # SmallArtec: 13 ToolArtec tools, chosen once (covering every rating of every task that the
  # available scans hold); ToolKinect is their simulated Kinect v2 scan.
  smallartec_tools: [adjustablespanner_artec, bottleopener_artec, can_artec, chopstick_artec,
                     forkbig_artec, knifekitchen2_artec, knifekitchen3_artec, pencil_artec,
                     ricespoon_artec, siliconespoon_artec, spatulaplasticgap_artec,
                     spatulawoodgap1_artec, woodenspoon2_artec]
  kinect: {}               # options of ptool.kinect.simulate_kinect_scan (defaults: Kinect v2)
  kinect_seed: 0
  figure_tools: [spatulaplasticgap_artec, woodenspoon2_artec, knifekitchen2_artec]

augment:
  ptools: data/ptools/toolweb.parquet
  out: data/augment/toolweb_augmented.parquet
  samples_per_pair: 100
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
  first_size: 3000
  balanced_size: 3000
  # Every task function is fitted on a seeded subsample of this many p-tools: the first on its
  # first set; the model and the validate stage's folds on ToolWeb's own and the simulated
  # augmented ones.
  fit_size: 2000
  tolerance: 0.05
  threshold_steps: 100
  # Per task, how many of a tool's candidates the task function ranks highest are simulated
  # (trial 0); the best rates the tool and is how it is held (our addition,
  # ptool.assessment.choice; 0: the task function's first choice and value, the paper's rule).
  # Chosen on the validate stage's folds, ToolWeb only, from k = 0, 1, 2, 3, 5, 10, 20: the
  # smallest k whose mean over two splits is within 0.002 of the best (python -m
  # scripts.check_trials --choose reports/validation/trials_check_seed*.csv). At most 20, so
  # that an assessment stays quick (a run is about 0.15 CPU s); every candidate (a median of
  # 59 per ToolWeb cloud) was not a choice. Scooping's k was chosen again by the same rule at
  # its floor of 3, from the floor trial's two splits (python -m scripts.floor_trials --task
  # scooping_grains --floors 3 --choose reports/validation/trials_floor_check.csv): 1 -> 2.
  check_candidates: {hammering_nail: 0, lifting_pancake: 20, rolling_dough: 20,
                     cutting_lasagna: 5, scooping_grains: 2}
  # Per task, over how many runs the chosen candidate is valued: the mean of trial 0 and
  # trials with placement jitter, a failed run at the score's floor (1: trial 0 alone). Rolling
  # 3, from the chosen-candidate trial on the validate stage's folds, ToolWeb only (python -m
  # scripts.chosen_trials --task rolling_dough --trials 1 3 --fold-seeds 2 0 1 ...,
  # reports/validation/trials_chosen_runs.csv): each split's mean over folds, 1 run / 3 runs,
  # 0.9636 / 0.9681, 0.9362 / 0.9476 and, the confirming split stated beforehand, 0.9651 /
  # 0.9677. The other tasks were not better with more runs in the physics alone (lifting's
  # trial lost: 0.950 -> 0.947) and keep 1.
  check_trials: {hammering_nail: 1, lifting_pancake: 1, rolling_dough: 3, cutting_lasagna: 1,
                 scooping_grains: 1}
  # 1 trial per augmented p-tool (the ToolWeb p-tools keep the simulate stage's 3): 10 000 distinct
  # training p-tools per task in 10 000 runs, so that `make repro` fits in 2 hours on 2 cores.
  trials: 1
  seed: 0
  gp:
    n_restarts: 0
    max_iter: 200
    warm_start_size: 1000
    n_threads: 2           # BLAS threads: the GP fits run alone, after the stage's simulations
  # Lowest ARD length-scale per task, in standard deviations of each input (0.01: the task
  # function's own bound). Chosen on the validate stage's folds, ToolWeb only
  # (scripts/validation_trials, reports/validation/trials_floor.csv): a floor of 3 keeps a task
  # function from memorising the training categories, which is what a held-out category needs.
  # Lifting lost with it (0.939 -> 0.909). Scooping kept the bound while its value was the task
  # function's (its floor-3 fit is degenerate: predictions of -853 to 827 grains on a 0-64
  # score); since the check rates a tool by a simulated value, only its ranking of the
  # candidates counts, and with floor 3 scooping's check (k = 1) rose from 0.910 to 0.937 on the
  # stage's split and from 0.916 to 0.922 on a second (scripts/floor_trials.py,
  # reports/validation/trials_floor_check.csv).
  length_scale_floor: {hammering_nail: 3.0, lifting_pancake: 0.01, rolling_dough: 3.0,
                       cutting_lasagna: 3.0, scooping_grains: 3.0}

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
  folds: 5
  scw_ideal_tools: 15
  scw_nu: 0.2
  random_draws: 10000
  margin_draws: 10000     # bootstrap draws of each margin's interval (ptool.evaluation.margins)
  workers: 2             # processes the chosen candidates' checks run in
  seed: 0

evaluate:
  testsets: [toolartec, smallartec, toolkinect]
  testsets_dir: data/testsets
  models_dir: models
  candidates_dir: data/candidates   # ScW's descriptors of the ToolWeb clouds without segments
  tasks: [hammering_nail, lifting_pancake, rolling_dough, cutting_lasagna, scooping_grains]
  use_given_segments: false
  scw_ideal_tools: 15
  scw_nu: 0.2
  random_draws: 100000
  margin_draws: 10000     # bootstrap draws of each margin's interval (ptool.evaluation.margins)
  interactive_views: 4
  workers: 2
  seed: 0
