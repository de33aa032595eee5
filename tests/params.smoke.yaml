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
