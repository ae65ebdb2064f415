cohandle_add_plugin(cohandle_plugin_primitive_fit SOURCES primitive_fit.cpp OUTPUT_NAME primitive-fit)
# CGAL (alpha wrapping, region growing, distance queries) is linked by this plugin only.
cohandle_add_plugin(cohandle_plugin_wrap_regions SOURCES wrap_regions.cpp LIBRARIES CGAL::CGAL OUTPUT_NAME wrap-regions)
