# fs_io: input files bounded before reading, asset paths kept inside a content root, outputs that
# replace nothing they should not (docs/hardening.md).
add_library(fs_io STATIC fs_io.c)
fs_public_headers(fs_io)
target_link_libraries(fs_io PUBLIC fs_base)
