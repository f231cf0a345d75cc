# fs_import: glTF scenes -> levels by a naming convention (docs/import.md); the command is game/cmd_import.c.
add_library(fs_import STATIC import_scene.c)
fs_public_headers(fs_import)
# engine/level's door resolver (turn / mirror -> vertex map, with the loader's messages) is private to
# engine/level: named here, as the executable names the private headers it uses
fs_private_headers(fs_import level)
target_link_libraries(fs_import PUBLIC fs_world PRIVATE fs_asset fs_level fs_io fs_image m)
