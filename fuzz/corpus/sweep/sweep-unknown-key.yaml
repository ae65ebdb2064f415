version: 1
name: s
pipeline: pipeline.yaml
gird:
  collection.count: [3, 4]
