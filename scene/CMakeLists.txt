# The bridge between core and render: render scenes of hands, objects, contacts and grasps, and
# contact sheets of many of them. The app, the inspector and the Python module all draw through it.
add_library(geomatch_scene scene_builder.cpp contact_sheet.cpp grasp_sheet.cpp)
target_link_libraries(geomatch_scene PUBLIC geomatch_hand geomatch_formats geomatch_render)
