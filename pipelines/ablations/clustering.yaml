# Ablation: YK14 Fig. 6 — the three clusterers on generated collections of 5, 10 and 20 models
# of two families: clustering accuracy and time against collection size, a line per clusterer
# and family. clustering-small.yaml is its 5-and-10 subset, for a quick look.
#   cohandle sweep pipelines/ablations/clustering.yaml --jobs 2
#   cohandle report runs/clustering            (runs/clustering/report.html)
# docs/ablations.md ("Shipped ablations") has the figures measured.
version: 1
name: clustering
pipeline: clustering-small.pipeline.yaml
grid:
  collection.generate: [cars, airplanes]
  stages.cluster.plugin: [constrained-mean-shift, gmm, hausdorff-mean-shift]
  collection.count: [5, 10, 20]
