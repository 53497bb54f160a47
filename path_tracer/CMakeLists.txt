twopass_module(twopass_path_tracer path_tracer twopass_scene twopass_image TBB::tbb)
