# The glTF tests build their fixtures with tinygltf; cgal_agreement_test.cpp checks our OFF, PLY
# and STL parsers against CGAL's readers.
target_link_libraries(test_io PRIVATE TinyGLTF::TinyGLTF CGAL::CGAL)
