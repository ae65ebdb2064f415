# pipelines/demo.yaml of cohandle with the cluster stage switched to this plugin's kmeans.
# Run with: COHANDLE_PLUGIN_PATH=build/lib/cohandle/plugins cohandle run pipelines/cars-kmeans.yaml
version: 1
name: cars-kmeans
seed: 1
collection: { generate: cars, count: 12, seed: 1 }
stages:
  segment:  { plugin: given-labels }
  abstract: { plugin: primitive-fit }
  cluster:  { plugin: kmeans, params: { clusters: 40, seed: 7 } }
output:
  segments: false
  format: obj
