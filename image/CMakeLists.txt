twopass_module(twopass_image image OpenImageIO::OpenImageIO PkgConfig::OCIO)
