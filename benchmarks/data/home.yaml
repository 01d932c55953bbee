# A second world for the people corpus (benchmarks/data/people.jsonl): a two-storey family home
# with a corner cafe and a corner shop on its street. Everything here is invented for the
# benchmark: coordinates in metres, one frame per floor. Schema: docs/world.md.
#
# Ground floor (1F): hallway with the robot's charging station, front door, kitchen (fridge,
# pantry, counter, sink), dining table, living room (sofa, coffee table, TV, Grandma's
# armchair), downstairs toilet, laundry room, garden (Mum's bench), and, down the street, the
# corner cafe and the corner shop. Upper floor (2F): landing, study (the user's desk), bedroom,
# bathroom (cabinet), Ken's room. The stair lift joins the two floors.

name: home
start: /home/1f/charger
user_place: /home/2f/study-desk

floors:
  1F: {frame: /home/1f}
  2F: {frame: /home/2f}

elevators:
  - name: the stair lift
    stops:
      1F: /home/1f/stairs-bottom
      2F: /home/2f/landing

places:
  # ---------------------------------------------------------------- 1F
  - symbol: /home/1f/charger
    name: the charging station
    floor: 1F
    x: 1.0
    y: 1.0
    yaw: 0
    aliases: [charging station, the charger, your charger, the dock, your dock, your base]
  - symbol: /home/1f/hallway
    name: the hallway
    floor: 1F
    x: 2.5
    y: 1.5
    yaw: 0
    aliases: [hallway, the hall, the entrance hall, the corridor]
  - symbol: /home/1f/front-door
    name: the front door
    floor: 1F
    x: 0.5
    y: 3.0
    yaw: 180
    aliases: [front door, the main door, the entrance, the door]
  - symbol: /home/1f/stairs-bottom
    name: the bottom of the stairs
    floor: 1F
    x: 4.0
    y: 2.0
    yaw: 90
    aliases: [the stairs, the staircase, the foot of the stairs, the stair lift downstairs]
  - symbol: /home/1f/kitchen
    name: the kitchen
    floor: 1F
    x: 8.0
    y: 2.0
    yaw: 0
    aliases: [kitchen, the middle of the kitchen]
  - symbol: /home/1f/fridge
    name: the fridge
    floor: 1F
    x: 9.5
    y: 0.8
    yaw: -90
    aliases: [fridge, refrigerator, the refrigerator, the kitchen fridge, the fridge in the kitchen]
    container:
      name: fridge
      closed: true
      items:
        - {item: Milk, description: a litre of semi-skimmed milk}
        - {item: Orange Juice, description: a carton of orange juice}
        - {item: Sparkling Water, description: a bottle of sparkling water}
        - {item: Cola, description: a can of cola}
        - {item: Beer, description: a bottle of lager}
        - {item: Strawberry Yogurt, description: a pot of yogurt}
        - {item: Cheddar, description: a block of cheese}
  - symbol: /home/1f/pantry
    name: the pantry
    floor: 1F
    x: 10.5
    y: 3.2
    yaw: 0
    aliases: [pantry, the pantry cupboard, the snack cupboard, the larder]
    container:
      name: pantry
      closed: true
      items:
        - {item: Salted Crisps, description: a bag of crisps}
        - {item: Chocolate Cookies, description: a packet of cookies}
        - {item: Crackers, description: a box of crackers}
        - {item: Granola Bar, description: oat and honey bar}
        - {item: Peanuts, description: salted peanuts}
  - symbol: /home/1f/kitchen-counter
    name: the kitchen counter
    floor: 1F
    x: 8.5
    y: 0.8
    yaw: -90
    aliases: [kitchen counter, the counter, the worktop, the countertop]
    surface: {width: 2.0, depth: 0.6, height: 0.9}
  - symbol: /home/1f/sink
    name: the kitchen sink
    floor: 1F
    x: 7.2
    y: 0.8
    yaw: -90
    aliases: [sink, the sink]
  - symbol: /home/1f/dining-table
    name: the dining table
    floor: 1F
    x: 8.0
    y: 4.5
    yaw: 90
    aliases: [dining table, the table, the kitchen table, the dinner table, the dining room]
    surface: {width: 1.6, depth: 0.9, height: 0.75}
  - symbol: /home/1f/living-room
    name: the living room
    floor: 1F
    x: 4.0
    y: 7.0
    yaw: 0
    aliases: [living room, the lounge, the sitting room, the front room]
  - symbol: /home/1f/sofa
    name: the sofa
    floor: 1F
    x: 3.0
    y: 8.5
    yaw: 90
    aliases: [sofa, the couch, couch]
  - symbol: /home/1f/coffee-table
    name: the coffee table
    floor: 1F
    x: 3.5
    y: 7.5
    yaw: 90
    aliases: [coffee table, the low table, the table in the living room]
    surface: {width: 1.0, depth: 0.5, height: 0.45}
  - symbol: /home/1f/tv
    name: the TV
    floor: 1F
    x: 4.0
    y: 9.5
    yaw: -90
    aliases: [TV, the television, the telly]
  - symbol: /home/1f/armchair
    name: Grandma's armchair
    floor: 1F
    x: 5.5
    y: 8.0
    yaw: 180
    aliases: [Grandma's armchair, Grandma's chair, the armchair, Grandma's place, Granny's chair]
    people: true
    person: Grandma
  - symbol: /home/1f/toilet
    name: the downstairs toilet
    floor: 1F
    x: 5.5
    y: 1.0
    yaw: -90
    aliases: [downstairs toilet, the toilet, the loo, the WC, the downstairs loo]
  - symbol: /home/1f/laundry
    name: the laundry room
    floor: 1F
    x: 11.0
    y: 5.5
    yaw: 0
    aliases: [laundry room, the laundry, the utility room, the washing machine]
  - symbol: /home/1f/back-door
    name: the back door
    floor: 1F
    x: 11.5
    y: 7.0
    yaw: 0
    aliases: [back door, the garden door, the kitchen door]
  - symbol: /home/1f/garden
    name: the garden
    floor: 1F
    x: 15.0
    y: 8.0
    yaw: 0
    aliases: [garden, the back garden, the backyard, the yard]
  - symbol: /home/1f/garden-bench
    name: Mum's bench
    floor: 1F
    x: 17.0
    y: 9.0
    yaw: 180
    aliases: [the garden bench, the bench, Mum's bench, Mum's place, Mom's bench]
    people: true
    person: Mum
  - symbol: /home/1f/cafe
    name: the corner cafe
    floor: 1F
    x: 40.0
    y: -5.0
    yaw: -90
    aliases: [corner cafe, the cafe, the café, cafe, the coffee shop, Luna, Luna Cafe,
              the cafe on the corner, the cafe down the street]
    person: the barista
    menu:
      title: LUNA CAFE
      items:
        - {item: Latte, price: "$4.20", description: espresso with steamed milk}
        - {item: Cappuccino, price: "$4.00", description: espresso with milk foam}
        - {item: Americano, price: "$3.20", description: espresso with hot water}
        - {item: Flat White, price: "$4.40", description: double espresso with microfoam}
        - {item: Hot Chocolate, price: "$3.80", description: cocoa with steamed milk}
        - {item: Croissant, price: "$2.90", description: butter croissant}
        - {item: Blueberry Muffin, price: "$3.10", description: muffin with blueberries}
        - {item: Ham and Cheese Toastie, price: "$6.50", description: toasted sandwich}
  - symbol: /home/1f/corner-shop
    name: the corner shop
    floor: 1F
    x: 46.0
    y: -5.0
    yaw: -90
    aliases: [corner shop, the shop, the store, the little shop, the convenience store,
              the shop on the corner, the grocery store]
    menu:
      title: CORNER SHOP
      items:
        - {item: Milk, price: "$1.50", description: a litre of whole milk}
        - {item: Bread, price: "$2.40", description: a sliced loaf}
        - {item: Eggs, price: "$3.00", description: six free-range eggs}
        - {item: Bananas, price: "$1.80", description: a bunch of bananas}
        - {item: Salted Crisps, price: "$1.20", description: a bag of crisps}
        - {item: Chocolate Bar, price: "$1.00", description: milk chocolate}
        - {item: Newspaper, price: "$2.00", description: today's paper}
        - {item: AA Batteries, price: "$4.50", description: a pack of four}

  # ---------------------------------------------------------------- 2F
  - symbol: /home/2f/landing
    name: the landing
    floor: 2F
    x: 4.0
    y: 2.0
    yaw: 90
    aliases: [landing, the upstairs landing, the top of the stairs, the upstairs hallway]
  - symbol: /home/2f/study-desk
    name: the desk in the study
    floor: 2F
    x: 2.0
    y: 5.0
    yaw: 180
    aliases: [my desk, the desk, your desk, the study, my study, the study desk, my office,
              the home office, the office]
    people: true
    person: the user
    surface: {width: 1.4, depth: 0.7, height: 0.74}
  - symbol: /home/2f/bookshelf
    name: the bookshelf
    floor: 2F
    x: 1.0
    y: 6.5
    yaw: 180
    aliases: [bookshelf, the bookcase, the shelf in the study, the bookshelves]
  - symbol: /home/2f/bedroom
    name: the bedroom
    floor: 2F
    x: 8.0
    y: 6.0
    yaw: 0
    aliases: [bedroom, my bedroom, the master bedroom, our bedroom, the big bedroom]
  - symbol: /home/2f/bedside-table
    name: the bedside table
    floor: 2F
    x: 9.5
    y: 7.0
    yaw: 0
    aliases: [bedside table, the nightstand, the night table, my nightstand]
    surface: {width: 0.5, depth: 0.4, height: 0.6}
  - symbol: /home/2f/bathroom
    name: the bathroom
    floor: 2F
    x: 7.0
    y: 1.5
    yaw: -90
    aliases: [bathroom, the upstairs bathroom, the washroom]
  - symbol: /home/2f/bathroom-cabinet
    name: the bathroom cabinet
    floor: 2F
    x: 7.8
    y: 0.6
    yaw: -90
    aliases: [bathroom cabinet, the cabinet, the medicine cabinet, the cabinet in the bathroom]
    container:
      name: cabinet
      closed: true
      items:
        - {item: Toothpaste, description: a tube of mint toothpaste}
        - {item: Plasters, description: a box of sticking plasters}
        - {item: Painkillers, description: a strip of paracetamol}
        - {item: Hand Cream, description: a small tube}
  - symbol: /home/2f/ken-room
    name: Ken's room
    floor: 2F
    x: 11.0
    y: 2.5
    yaw: 90
    aliases: [Ken's room, Ken's bedroom, Ken's desk, the kids' room, Ken's place]
    people: true
    person: Ken
