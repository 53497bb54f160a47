# The render-ready scene (Embree) and the glTF loader are separate libraries: the passes
# and their tests build scenes in code and need not link tinygltf.
twopass_module(twopass_scene scene twopass_materials twopass_media embree TBB::tbb)
twopass_module(twopass_gltf scene/gltf twopass_scene tinygltf OpenImageIO::OpenImageIO)
# Next-event estimation weighs every light at each shading point (LightSampler::directWeights):
# without errno for sqrt the loop has no branch and is vectorized. Nothing reads errno.
set_source_files_properties(light_sampler.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
