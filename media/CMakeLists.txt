twopass_module(twopass_media media)
