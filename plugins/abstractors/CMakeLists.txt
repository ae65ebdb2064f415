cohandle_add_plugin(cohandle_plugin_primitive_fit primitive_fit.cpp)
set_target_properties(cohandle_plugin_primitive_fit PROPERTIES OUTPUT_NAME primitive-fit)
# CGAL (alpha wrapping, region growing, distance queries) is linked by this plugin only.
cohandle_add_plugin(cohandle_plugin_wrap_regions wrap_regions.cpp)
target_link_libraries(cohandle_plugin_wrap_regions PRIVATE CGAL::CGAL)
set_target_properties(cohandle_plugin_wrap_regions PROPERTIES OUTPUT_NAME wrap-regions)
