# Ablation: the three clusterers on small collections of two generated families, as YK14 Fig. 6
# (accuracy and time against collection size per clusterer), in under a minute.
#   cohandle sweep pipelines/ablations/clustering-small.yaml --jobs 2
#   cohandle results runs/clustering-small
# docs/ablations.md describes sweep files and the results.
version: 1
name: clustering-small
pipeline: clustering-small.pipeline.yaml
grid:
  collection.generate: [cars, airplanes]
  stages.cluster.plugin: [constrained-mean-shift, gmm, hausdorff-mean-shift]
  collection.count: [5, 10]
