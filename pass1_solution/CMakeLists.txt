# Pass 1's public face: the solution (elements with their radiosity, links, corner values,
# specular-chain classes) and its file, which pass 2 and the first-pass image read.
twopass_module(twopass_pass1_solution pass1_solution twopass_scene TBB::tbb)
