// The plugin's manifest: its name, version and description, and the one stage it provides.
// COHANDLE_PLUGIN exports the function the host looks for (cohandle_plugin_manifest) and stamps
// the plugin ABI of the cohandle headers this is compiled against.
#include <cohandle/plugin/manifest.h>

#include "kmeans_clusterer.h"

COHANDLE_PLUGIN("kmeans", KMEANS_PLUGIN_VERSION, "k-means clustering of surfaces (an example third-party plugin)") {
  registrar.add<cohandle_kmeans::KMeansClusterer>(
      "kmeans", "k-means++ and Lloyd on the 15-D surface features; seed clusters are never split",
      cohandle_kmeans::kmeans_schema());
}
