# The glTF tests build their fixtures with tinygltf.
target_link_libraries(test_io PRIVATE TinyGLTF::TinyGLTF)
