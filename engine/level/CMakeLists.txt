# fs_level: level JSON (docs/level-format.md, content/schema/level.schema.json) <-> fs_world.
add_library(fs_level STATIC fs_level_load.c fs_level_save.c level_json.c level_door.c level_facts.c)
fs_public_headers(fs_level)
target_link_libraries(fs_level PUBLIC fs_world PRIVATE fs_asset fs_io fs_image PkgConfig::JANSSON m)
