version: 1
name: s
pipeline: pipeline.yaml
grid:
  collection.count: []
