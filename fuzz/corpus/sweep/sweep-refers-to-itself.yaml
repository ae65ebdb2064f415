version: 1
name: s
pipeline: sweep.yaml
grid:
  collection.count: [3, 4]
