"""The pipeline's edges: `runner` runs one stage notebook through papermill and exports it
reproducibly; `params` reads a stage's section of params.yaml."""
