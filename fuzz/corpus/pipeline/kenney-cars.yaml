# The 20 real low-poly cars of the shared data set: segmented by their OBJ groups, abstracted
# into primitives, clustered, and the handle model learned (YK14 §4).
# The path is relative to this file: the data sits beside the repository, in ../shared/data.
version: 1
name: kenney-cars
collection: { path: ../../shared/data/kenney-cars, labels: obj-groups }
stages:
  segment:  { plugin: given-labels }
  abstract: { plugin: primitive-fit }
  cluster:  { plugin: constrained-mean-shift }
output:
  segments: true
