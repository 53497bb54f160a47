twopass_module(twopass_pass1 pass1_hmcr twopass_scene twopass_image TBB::tbb)
