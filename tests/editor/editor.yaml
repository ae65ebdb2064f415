# The editor's tests (editor_fixture.h) and its browser test (browser_test.sh): four generated
# cars learned with given labels, primitive fit and mean shift; lp propagation, the influence
# deformer, and one semantic parameter.
version: 1
name: editor-test
seed: 1
collection: { generate: cars, count: 4, seed: 1 }
stages:
  segment:   { plugin: given-labels }
  abstract:  { plugin: primitive-fit }
  cluster:   { plugin: constrained-mean-shift }
  propagate: { plugin: lp }
  deform:    { plugin: influence }
semantic:
  front-wheel.radius: "wheel-front-left:radial r"
output: { segments: false }
