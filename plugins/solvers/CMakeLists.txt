# Propagators (stage kind "propagate"): sqp (NLopt SLSQP), ceres (Ceres, smoothed L1), he-sun (HS19
# Eq. 6), lp (GLPK simplex). They share the internal L1 code under l1/ through static libraries; NLopt,
# Ceres and GLPK are dependencies of these plugins only.
# NLopt: its C API (nlopt.h, libnlopt-dev), which reports results as codes rather than exceptions.
find_package(NLopt REQUIRED CONFIG)
find_package(Ceres REQUIRED)

# GLPK (libglpk-dev): lp's simplex, and the finish's local LP at degenerate vertices.
find_path(COHANDLE_GLPK_INCLUDE glpk.h REQUIRED)
find_library(COHANDLE_GLPK_LIBRARY glpk REQUIRED)

add_library(cohandle_solvers_l1 STATIC l1/l1_problem.cpp l1/active_set_finish.cpp l1/equality_reduction.cpp)
target_include_directories(cohandle_solvers_l1 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${COHANDLE_GLPK_INCLUDE})
target_link_libraries(cohandle_solvers_l1 PUBLIC cohandle::core PRIVATE ${COHANDLE_GLPK_LIBRARY})
set_target_properties(cohandle_solvers_l1 PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(cohandle_solvers_slsqp STATIC l1/slsqp_l1.cpp)
target_link_libraries(cohandle_solvers_slsqp PUBLIC cohandle_solvers_l1 PRIVATE NLopt::nlopt)
set_target_properties(cohandle_solvers_slsqp PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(cohandle_solvers_smoothed STATIC l1/smoothed_l1_ceres.cpp)
target_link_libraries(cohandle_solvers_smoothed PUBLIC cohandle_solvers_l1 PRIVATE Ceres::ceres)
set_target_properties(cohandle_solvers_smoothed PROPERTIES POSITION_INDEPENDENT_CODE ON)

cohandle_add_plugin(cohandle_plugin_sqp sqp.cpp)
target_link_libraries(cohandle_plugin_sqp PRIVATE cohandle_solvers_slsqp)
set_target_properties(cohandle_plugin_sqp PROPERTIES OUTPUT_NAME sqp)

cohandle_add_plugin(cohandle_plugin_ceres ceres.cpp)
target_link_libraries(cohandle_plugin_ceres PRIVATE cohandle_solvers_smoothed)
set_target_properties(cohandle_plugin_ceres PROPERTIES OUTPUT_NAME ceres)

cohandle_add_plugin(cohandle_plugin_he_sun he_sun.cpp)
target_link_libraries(cohandle_plugin_he_sun PRIVATE cohandle_solvers_slsqp cohandle_solvers_smoothed)
set_target_properties(cohandle_plugin_he_sun PROPERTIES OUTPUT_NAME he-sun)

# lp: GLPK's simplex on the split form of the L1 objective.
cohandle_add_plugin(cohandle_plugin_lp lp.cpp)
target_include_directories(cohandle_plugin_lp PRIVATE ${COHANDLE_GLPK_INCLUDE})
target_link_libraries(cohandle_plugin_lp PRIVATE cohandle_solvers_l1 ${COHANDLE_GLPK_LIBRARY})
set_target_properties(cohandle_plugin_lp PROPERTIES OUTPUT_NAME lp)
