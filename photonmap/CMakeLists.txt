# Jensen's photon mapping, the lecture's other baseline. nanoflann (libnanoflann-dev) is
# header-only: its kd-tree is included by photon_map.cpp alone.
twopass_module(twopass_photonmap photonmap twopass_scene twopass_image TBB::tbb)
