twopass_module(twopass_pass2 pass2_gather twopass_pass1 twopass_scene twopass_image TBB::tbb)
