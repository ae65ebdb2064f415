# Ablation: the two abstractors — fitted primitives (YK14 §4.1) against alpha wraps split by
# region growing — on two generated families: coverage, surfaces, clustering accuracy and the
# handles learned, and the time each takes.
#   cohandle sweep pipelines/ablations/abstraction.yaml --jobs 2
#   cohandle report runs/abstraction
version: 1
name: abstraction
pipeline: abstraction.pipeline.yaml
grid:
  collection.generate: [cars, airplanes]
  stages.abstract.plugin: [primitive-fit, wrap-regions]
