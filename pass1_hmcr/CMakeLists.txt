twopass_module(twopass_pass1 pass1_hmcr twopass_pass1_solution twopass_scene TBB::tbb)
