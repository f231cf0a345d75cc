# fs_import: glTF scenes -> levels by a naming convention (docs/import.md); the command is game/cmd_import.c.
add_library(fs_import STATIC import_scene.c)
target_include_directories(fs_import PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# fs_level for the door resolver (turn / mirror -> vertex map, engine/level/level_door.h)
target_link_libraries(fs_import PUBLIC fs_world PRIVATE fs_asset fs_level fs_io fs_image m)
