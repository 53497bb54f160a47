# The method layer: runs the methods by name (budgets, passes in order, frames) for the
# command line, batch work and the benchmarks.
twopass_module(twopass_render render twopass_path_tracer twopass_pass1 twopass_firstpass twopass_pass2 twopass_radiosity twopass_photonmap twopass_image)
