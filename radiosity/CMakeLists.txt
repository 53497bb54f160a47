twopass_module(twopass_radiosity radiosity twopass_scene twopass_image TBB::tbb)
