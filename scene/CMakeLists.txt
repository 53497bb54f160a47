# The render-ready scene (Embree) and the glTF loader are separate libraries: the passes
# and their tests build scenes in code and need not link tinygltf.
twopass_module(twopass_scene scene twopass_materials embree TBB::tbb)
twopass_module(twopass_gltf scene/gltf twopass_scene tinygltf OpenImageIO::OpenImageIO)
