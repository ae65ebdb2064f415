version: 1
pipeline: p.yaml
points:
  - { collection.count: 3 }
  - { seed: 5, collection.count: 4 }
