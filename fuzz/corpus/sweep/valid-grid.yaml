version: 1
name: s
pipeline: p.yaml
set:
  seed: 2
grid:
  collection.count: [3, 4]
  stages.segment.plugin: [given-labels, components-creases]
repeat: 2
