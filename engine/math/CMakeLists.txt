add_library(fs_math STATIC fs_math.c)
fs_public_headers(fs_math)
target_link_libraries(fs_math PUBLIC m)
