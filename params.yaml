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
