# The default world: the University of Tokyo Engineering Building 2 (eng2), as the JSK robots know it.
#
# The 71 spot symbols come from jsk_maps `eng2-scene.l` (JSK Robotics Laboratory, BSD licence),
# via /work/shared/corpora/jsk-eng2-spots.json. The coordinates, names, aliases and contents
# (menu, fridge, desks) are made up for the simulated world: plausible, not surveyed.
# jsk_maps names no elevator hall on 3F, so the elevator stops at /eng2/3f/cross-road there.
# Coordinates are metres in each floor's map frame; yaw is in degrees, counter-clockwise from x.
# Schema: docs/world.md.

name: eng2
start: /eng2/7f/room73B2-base
user_place: /eng2/7f/room73B2-desk-front

floors:
  1F: {frame: /eng2/1f}
  2F: {frame: /eng2/2f}
  3F: {frame: /eng2/3f}
  7F: {frame: /eng2/7f}
  8F: {frame: /eng2/8f}

elevators:
  - name: the main elevator
    stops:
      1F: /eng2/1f/elevator-outside
      2F: /eng2/2f/elevator-outside
      3F: /eng2/3f/cross-road   # jsk_maps has no 3F elevator-outside spot
      7F: /eng2/7f/elevator-outside
      8F: /eng2/8f/elevator-outside

places:
  # ---------------------------------------------------------------- 1F
  - {symbol: /eng2/1f, name: 1F, floor: 1F, x: 0.0, y: 0.0, yaw: 0, kind: floor}
  - symbol: /eng2/1f/elevator-outside
    name: the 1F elevator hall
    floor: 1F
    x: 21.6
    y: 3.4
    yaw: 90
    aliases: [1F elevator hall, the elevator hall on 1F, the elevator on 1F, the elevator,
              the first floor elevator hall]
  - symbol: /eng2/1f/elevator_call_panel_front
    name: the 1F elevator call panel
    floor: 1F
    x: 20.4
    y: 3.9
    yaw: 90
    aliases: [1F elevator call panel, the elevator button on 1F]
  - {symbol: /eng2/1f/floor-plane, name: 1F floor plane, floor: 1F, x: 0.0, y: 0.0, yaw: 0,
     kind: floor}
  - symbol: /eng2/1f/garbage_front
    name: the 1F garbage station
    floor: 1F
    x: 34.2
    y: -6.1
    yaw: 180
    aliases: [garbage station, the garbage collection point, the garbage area]

  # ---------------------------------------------------------------- 2F
  - {symbol: /eng2/2f, name: 2F, floor: 2F, x: 0.0, y: 0.0, yaw: 0, kind: floor}
  - symbol: /eng2/2f/elevator-outside
    name: the 2F elevator hall
    floor: 2F
    x: 21.6
    y: 3.4
    yaw: 90
    aliases: [2F elevator hall, the elevator hall on 2F, the elevator on 2F, the elevator,
              the second floor elevator hall]
  - symbol: /eng2/2f/elevator_call_panel
    name: the 2F elevator call panel
    floor: 2F
    x: 20.2
    y: 4.6
    yaw: 90
    aliases: [2F elevator call panel, the elevator button on 2F]
  - symbol: /eng2/2f/elevator_call_panel-front
    name: the front of the 2F elevator call panel
    floor: 2F
    x: 20.2
    y: 3.9
    yaw: 90
    aliases: [in front of the 2F elevator call panel]
  - symbol: /eng2/2f/elevator_inside_panel
    name: the 2F elevator inside panel
    floor: 2F
    x: 22.9
    y: 6.2
    yaw: 180
    aliases: [2F elevator inside panel]
  - symbol: /eng2/2f/elevator_inside_panel-front
    name: the front of the 2F elevator inside panel
    floor: 2F
    x: 22.3
    y: 6.2
    yaw: 180
    aliases: [in front of the 2F elevator inside panel]
  - {symbol: /eng2/2f/floor-plane, name: 2F floor plane, floor: 2F, x: 0.0, y: 0.0, yaw: 0,
     kind: floor}
  - symbol: /eng2/2f/subway-front
    name: Subway
    floor: 2F
    x: 8.7
    y: -4.2
    yaw: -90
    aliases: [the Subway, Subway, the sandwich shop, sandwich shop, subway shop,
              the Subway on 2F, the Subway shop]
    menu:
      title: SUBWAY
      items:
        - {item: Chili Chicken, price: "¥580", description: chicken with spicy chili sauce}
        - {item: Chicken Teriyaki, price: "¥620", description: grilled chicken with teriyaki sauce}
        - {item: Roast Beef, price: "¥690", description: sliced roast beef}
        - {item: Egg, price: "¥450", description: egg salad}
        - {item: BLT, price: "¥520", description: "bacon, lettuce and tomato"}
        - {item: Avocado Veggie, price: "¥500", description: avocado and vegetables}
  - symbol: /eng2/2f/subway-lunchset
    name: the Subway lunch set shelf
    floor: 2F
    x: 10.1
    y: -5.0
    yaw: -90
    aliases: [Subway lunch set shelf, the lunch set shelf, the lunch sets]
  - symbol: /eng2/2f/subway-register
    name: the Subway register
    floor: 2F
    x: 7.2
    y: -5.3
    yaw: -90
    aliases: [Subway register, the register, the cash register, the checkout]

  # ---------------------------------------------------------------- 3F
  - {symbol: /eng2/3f, name: 3F, floor: 3F, x: 0.0, y: 0.0, yaw: 0, kind: floor}
  - symbol: /eng2/3f/cross-road
    name: the 3F crossroads
    floor: 3F
    x: 21.0
    y: 3.0
    yaw: 90
    aliases: [3F crossroads, the corridor crossing on 3F, the 3F elevator hall,
              the elevator hall on 3F, the elevator on 3F, the elevator]
  - {symbol: /eng2/3f/floor-plane, name: 3F floor plane, floor: 3F, x: 0.0, y: 0.0, yaw: 0,
     kind: floor}
  - symbol: /eng2/3f/room-31A-center
    name: room 31A
    floor: 3F
    x: 6.5
    y: 9.0
    yaw: 0
    aliases: [31A, the center of room 31A, room 31A center, the middle of room 31A]
  - symbol: /eng2/3f/room-31A-front
    name: the entrance of room 31A
    floor: 3F
    x: 9.8
    y: 4.1
    yaw: 90
    aliases: [room 31A entrance, in front of room 31A, the door of room 31A]
  - symbol: /eng2/3f/room-31A-inaba-front
    name: Inaba's desk
    floor: 3F
    x: 4.2
    y: 11.3
    yaw: 180
    aliases: [Inaba's desk, Professor Inaba's desk, Inaba's place, Inaba-sensei's desk]
    people: true
    person: Professor Inaba
  - symbol: /eng2/3f/room-31A-inoue-front
    name: Inoue's desk
    floor: 3F
    x: 7.9
    y: 11.6
    yaw: 180
    aliases: [Inoue's desk, Inoue's place]
    people: true
    person: Inoue
  - symbol: /eng2/3f/small-kitchen
    name: the 3F kitchen
    floor: 3F
    x: 27.5
    y: 1.2
    yaw: 0
    aliases: [3F kitchen, the small kitchen, the kitchen, the kitchen on 3F]

  # ---------------------------------------------------------------- 7F
  - {symbol: /eng2/7f, name: 7F, floor: 7F, x: 0.0, y: 0.0, yaw: 0, kind: floor}
  - symbol: /eng2/7f/before-elevator
    name: the 7F corridor by the elevator
    floor: 7F
    x: 18.9
    y: 2.6
    yaw: 0
    aliases: [7F corridor by the elevator, the corridor before the elevator on 7F]
  - symbol: /eng2/7f/combustible-trashbox-front
    name: the combustible trash box
    floor: 7F
    x: 17.3
    y: 1.1
    yaw: -90
    aliases: [combustible trash box, the burnable trash, the burnable garbage bin,
              combustible garbage]
  - symbol: /eng2/7f/elevator-outside
    name: the 7F elevator hall
    floor: 7F
    x: 21.6
    y: 3.4
    yaw: 90
    aliases: [7F elevator hall, the elevator hall on 7F, the elevator on 7F, the elevator,
              the seventh floor elevator hall]
  - symbol: /eng2/7f/elevator_call_panel
    name: the 7F elevator call panel
    floor: 7F
    x: 20.2
    y: 4.6
    yaw: 90
    aliases: [7F elevator call panel, the elevator button on 7F]
  - symbol: /eng2/7f/elevator_call_panel-front
    name: the front of the 7F elevator call panel
    floor: 7F
    x: 20.2
    y: 3.9
    yaw: 90
    aliases: [in front of the 7F elevator call panel]
  - symbol: /eng2/7f/elevator_inside_panel
    name: the 7F elevator inside panel
    floor: 7F
    x: 22.9
    y: 6.2
    yaw: 180
    aliases: [7F elevator inside panel]
  - symbol: /eng2/7f/elevator_inside_panel-front
    name: the front of the 7F elevator inside panel
    floor: 7F
    x: 22.3
    y: 6.2
    yaw: 180
    aliases: [in front of the 7F elevator inside panel]
  - {symbol: /eng2/7f/floor-plane, name: 7F floor plane, floor: 7F, x: 0.0, y: 0.0, yaw: 0,
     kind: floor}
  - symbol: /eng2/7f/mini-kitchen-A-inside
    name: the 7F mini kitchen
    floor: 7F
    x: 25.8
    y: 1.4
    yaw: 0
    aliases: [7F mini kitchen, the mini kitchen, the kitchen, mini kitchen A on 7F,
              the kitchen on 7F]
  - symbol: /eng2/7f/non-combustible-trashbox-front
    name: the non-combustible trash box
    floor: 7F
    x: 16.5
    y: 1.1
    yaw: -90
    aliases: [non-combustible trash box, the non-burnable trash, the non-burnable garbage bin,
              non-combustible garbage]
  - {symbol: /eng2/7f/room73A1-front, name: room 73A1, floor: 7F, x: 30.4, y: 4.0, yaw: 90,
     aliases: [73A1, the entrance of room 73A1, the door of room 73A1]}
  - {symbol: /eng2/7f/room73A2-front, name: room 73A2, floor: 7F, x: 34.1, y: 4.0, yaw: 90,
     aliases: [73A2, the entrance of room 73A2, the door of room 73A2]}
  - symbol: /eng2/7f/room73A3-base
    name: room 73A3
    floor: 7F
    x: 39.5
    y: 8.2
    yaw: 0
    aliases: [73A3, the middle of room 73A3]
  - symbol: /eng2/7f/room73A3-front
    name: the entrance of room 73A3
    floor: 7F
    x: 37.8
    y: 4.0
    yaw: 90
    aliases: [room 73A3 entrance, in front of room 73A3, the door of room 73A3]
  - symbol: /eng2/7f/room73A3-front1
    name: the second entrance of room 73A3
    floor: 7F
    x: 41.6
    y: 4.0
    yaw: 90
    aliases: [room 73A3 second entrance, the other door of room 73A3]
  - symbol: /eng2/7f/room73A3-printer-front
    name: the printer
    floor: 7F
    x: 40.7
    y: 10.9
    yaw: 90
    aliases: [printer, the printer in 73A3, the 73A3 printer, the lab printer]
  - {symbol: /eng2/7f/room73A4-front, name: room 73A4, floor: 7F, x: 45.3, y: 4.0, yaw: 90,
     aliases: [73A4, the entrance of room 73A4, the door of room 73A4]}
  - symbol: /eng2/7f/room73B1-kurotobi
    name: Kurotobi's desk
    floor: 7F
    x: 12.4
    y: 13.8
    yaw: 90
    aliases: [Kurotobi's desk, Kurotobi's place]
    people: true
    person: Kurotobi
  - symbol: /eng2/7f/room73B1-nakanishi
    name: Nakanishi's desk
    floor: 7F
    x: 14.1
    y: 13.2
    yaw: 90
    aliases: [Nakanishi's desk, Nakanishi's place]
    people: true
    person: Nakanishi
  - symbol: /eng2/7f/room73B2-base
    name: room 73B2
    floor: 7F
    x: 4.0
    y: 8.0
    yaw: 0
    aliases: [73B2, the lab, the robot's base, the base, home base, room 73B2 base]
  - symbol: /eng2/7f/room73B2-center
    name: the center of room 73B2
    floor: 7F
    x: 5.5
    y: 9.5
    yaw: 0
    aliases: [the middle of room 73B2, room 73B2 center, the middle of the lab]
  - symbol: /eng2/7f/room73B2-counter-side
    name: the counter
    floor: 7F
    x: 2.3
    y: 11.4
    yaw: 180
    aliases: [counter, the kitchen counter, the counter in 73B2]
  - symbol: /eng2/7f/room73B2-desk-back
    name: the back of the desk
    floor: 7F
    x: 7.2
    y: 13.1
    yaw: -90
    aliases: [behind the desk, the back of my desk]
  - symbol: /eng2/7f/room73B2-desk-front
    name: the user's desk
    floor: 7F
    x: 7.2
    y: 11.2
    yaw: 90
    aliases: [my desk, the desk, your desk, user's desk, the desk in 73B2]
    people: true
    person: the user
    surface: {width: 1.2, depth: 0.7, height: 0.72}
  - symbol: /eng2/7f/room73B2-door-front
    name: the door of room 73B2
    floor: 7F
    x: 8.6
    y: 4.6
    yaw: -90
    aliases: [the lab door, the door, 73B2 door, the entrance of room 73B2]
  - symbol: /eng2/7f/room73B2-fetch-dock-entrance
    name: the Fetch dock entrance
    floor: 7F
    x: 1.6
    y: 6.0
    yaw: 180
    aliases: [Fetch dock entrance, the entrance of the charging dock]
  - symbol: /eng2/7f/room73B2-fetch-dock-front
    name: the Fetch dock
    floor: 7F
    x: 0.9
    y: 6.8
    yaw: 180
    aliases: [Fetch dock, the charging dock, the charger]
  - symbol: /eng2/7f/room73B2-fetch-dock2-front
    name: the second Fetch dock
    floor: 7F
    x: 0.9
    y: 7.9
    yaw: 180
    aliases: [Fetch dock 2, the second charging dock, the other charger]
  - symbol: /eng2/7f/room73B2-fridge-front
    name: the fridge
    floor: 7F
    x: 1.8
    y: 12.6
    yaw: 180
    aliases: [fridge, the fridge, refrigerator, the refrigerator, the 73B2 fridge,
              the fridge in 73B2, the fridge in room 73B2]
    container:
      name: fridge
      closed: true
      items:
        - {item: Georgia Emerald Mountain Blend, description: canned coffee}
        - {item: Wonda Wonderful Coffee Morning Shot, description: canned coffee}
        - {item: Boss Coffee, description: canned coffee}
        - {item: Oi Ocha Green Tea, description: green tea}
        - {item: Pocari Sweat, description: sports drink}
  - symbol: /eng2/7f/room73B2-kitchen-door-front
    name: the kitchen door of room 73B2
    floor: 7F
    x: 2.9
    y: 10.0
    yaw: 90
    aliases: [the kitchen door, the door to the kitchen corner]
  - symbol: /eng2/7f/room73B2-microwave-front
    name: the microwave
    floor: 7F
    x: 2.3
    y: 13.4
    yaw: 180
    aliases: [microwave, the microwave oven]
  - symbol: /eng2/7f/room73B2-sink-front0
    name: the sink
    floor: 7F
    x: 2.3
    y: 14.3
    yaw: 180
    aliases: [sink, the kitchen sink, the left side of the sink]
  - symbol: /eng2/7f/room73B2-sink-front1
    name: the right side of the sink
    floor: 7F
    x: 2.3
    y: 15.0
    yaw: 180
    aliases: [the other side of the sink]
  - symbol: /eng2/7f/room73B2-table-front1
    name: the table
    floor: 7F
    x: 5.6
    y: 7.2
    yaw: 90
    aliases: [table, the table, the big table, the front of the table, the lab table]
  - symbol: /eng2/7f/room73B2-table-side1
    name: the side of the table
    floor: 7F
    x: 4.3
    y: 8.4
    yaw: 0
    aliases: [table, the table, the table side]
  - symbol: /eng2/7f/room73B2-trashbox-front
    name: the trash box in 73B2
    floor: 7F
    x: 8.9
    y: 6.3
    yaw: 0
    aliases: [the trash box, the trash can, the garbage can, the bin]
  - symbol: /eng2/7f/room73B2-tv-desk
    name: the TV desk
    floor: 7F
    x: 9.1
    y: 9.8
    yaw: 0
    aliases: [TV desk, the desk by the TV, the TV table]
  - symbol: /eng2/7f/room73B2-tv-front
    name: the TV
    floor: 7F
    x: 8.2
    y: 9.8
    yaw: 0
    aliases: [TV, the television, in front of the TV]

  # ---------------------------------------------------------------- 8F
  - {symbol: /eng2/8f, name: 8F, floor: 8F, x: 0.0, y: 0.0, yaw: 0, kind: floor}
  - symbol: /eng2/8f/elevator-outside
    name: the 8F elevator hall
    floor: 8F
    x: 21.6
    y: 3.4
    yaw: 90
    aliases: [8F elevator hall, the elevator hall on 8F, the elevator on 8F, the elevator,
              the eighth floor elevator hall]
  - symbol: /eng2/8f/elevator_call_panel
    name: the 8F elevator call panel
    floor: 8F
    x: 20.2
    y: 4.6
    yaw: 90
    aliases: [8F elevator call panel, the elevator button on 8F]
  - symbol: /eng2/8f/elevator_call_panel-front
    name: the front of the 8F elevator call panel
    floor: 8F
    x: 20.2
    y: 3.9
    yaw: 90
    aliases: [in front of the 8F elevator call panel]
  - symbol: /eng2/8f/elevator_inside_panel
    name: the 8F elevator inside panel
    floor: 8F
    x: 22.9
    y: 6.2
    yaw: 180
    aliases: [8F elevator inside panel]
  - symbol: /eng2/8f/elevator_inside_panel-front
    name: the front of the 8F elevator inside panel
    floor: 8F
    x: 22.3
    y: 6.2
    yaw: 180
    aliases: [in front of the 8F elevator inside panel]
  - {symbol: /eng2/8f/floor-plane, name: 8F floor plane, floor: 8F, x: 0.0, y: 0.0, yaw: 0,
     kind: floor}
  - symbol: /eng2/8f/mini-kitchen-A-inside
    name: the 8F mini kitchen
    floor: 8F
    x: 25.8
    y: 1.4
    yaw: 0
    aliases: [8F mini kitchen, the mini kitchen, the kitchen, mini kitchen A on 8F,
              the kitchen on 8F]
  - {symbol: /eng2/8f/room83b1-front, name: room 83B1, floor: 8F, x: 12.0, y: 4.0, yaw: 90,
     aliases: [83B1, the entrance of room 83B1, the door of room 83B1]}
