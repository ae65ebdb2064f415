# YK14's analysis (§4.1-4.4) on 19 generated cars: given part labels, primitive abstraction,
# seed clusters, constrained mean-shift, then the learned handle model.
version: 1
name: yk14-cars
seed: 1
collection: { generate: cars, count: 19, seed: 1 }
stages:
  segment:  { plugin: given-labels }
  abstract: { plugin: primitive-fit, params: { coverage: 0.9 } }
  seeds:    { distance_factor: 0.1 }
  cluster:  { plugin: constrained-mean-shift }
  learn:    { translation_std: 0.05, rotation_std_deg: 10, scale_std: 0.05, family_threshold: 0.9 }
output: { segments: false }
