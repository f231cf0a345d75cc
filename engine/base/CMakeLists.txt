add_library(fs_base STATIC fs_base.c)
fs_public_headers(fs_base)
