# The built-in skill library: the robot's registered functions.
#
# Each skill has a name, the verb the planner writes a step with, a description for the planner,
# the EusLisp method it calls, the robot backend's method, an approval level, parameters with kinds, and training phrases for
# the compiler, where {param} marks where an argument stands. A parameter that may hold an
# @variable@ says how the variable is expanded on site under `expand`.
# The schema is documented in docs/skills.md.
version: 1
skills:
  - name: go_to
    verb: Go to
    description: Move to a place in the building, riding the elevator when the floor changes.
    eus: go-to
    robot: navigate
    params:
      - {name: place, kind: place}
    phrases:
      - go to {place}
      - go back to {place}
      - head to {place}
      - head over to {place}
      - move to {place}
      - navigate to {place}
      - walk to {place}
      - come to {place}
      - come back to {place}
      - return to {place}
      - drive to {place}
      - proceed to {place}
      - get to {place}
      - approach {place}
      - visit {place}
      - go near {place}
      - go over to {place}
      - go close to {place}
      - move close to {place}
      - come over to {place}
      - go next to {place}
      - go into {place}
      - go inside {place}
      - go in {place}
      - go towards {place}
      - move towards {place}
      - move near {place}
      - move next to {place}
      - move into {place}
      - walk towards {place}
      - come near {place}
      - enter {place}
      - reach {place}

  - name: buy
    verb: Buy
    description: Buy an item at the shop where the robot is, asking the staff and paying.
    eus: buy
    robot: buy
    approval: confirm
    params:
      - name: item
        kind: item
        expand:
          look: menu
          prompt: List the food on the menu with name and price.
          keys: [item, price, description]
          present: buttons
    phrases:
      - buy {item}
      - purchase {item}
      - order {item}
      - get {item} from the shop
      - pay for {item}

  - name: pick
    verb: Pick
    description: Pick up an object where the robot is (from an open container or a surface).
    eus: pick
    robot: pick
    params:
      - name: object
        kind: object
        expand:
          look: container
          open: true
          prompt: List every {variable} you can see, with its name and a short description.
          keys: [item, description]
          present: buttons
    phrases:
      - pick {object}
      - pick up {object}
      - pick {object} up
      - grab {object}
      - take {object}
      - take out {object}
      - get {object}
      - fetch {object}
      - grasp {object}
      - catch {object}
      - collect {object}
      - retrieve {object}

  - name: place
    verb: Place
    description: Put the held object down on a surface here.
    eus: place
    robot: place
    params:
      - {name: target, kind: text, required: false}
      - {name: object, kind: object, required: false}
    phrases:
      - place it
      - place it on {target}
      - place it in {target}
      - place {object} on {target}
      - place {object} in {target}
      - put it down
      - put it on {target}
      - put it in {target}
      - put it into {target}
      - put it inside {target}
      - put it under {target}
      - put it down on {target}
      - put {object} on {target}
      - put {object} in {target}
      - put {object} into {target}
      - put {object} inside {target}
      - put {object} under {target}
      - put {object} down on {target}
      - set it down
      - set it on {target}
      - set it down on {target}
      - leave it on {target}
      - leave it in {target}
      - leave {object} on {target}
      - leave {object} in {target}
      - drop {object} in {target}
      - drop {object} on {target}
      - hang {object} in {target}
      - hang {object} on {target}
      - drop it off
      - drop it on {target}
      - release it
      - release {object}
      - release {object} on {target}

  - name: pass
    verb: Pass
    description: Hand the held object over to the person in front of the robot.
    eus: pass
    robot: hand_over
    approval: confirm
    params:
      - {name: person, kind: person, required: false}
    phrases:
      - pass
      - pass it
      - pass it to {person}
      - pass it over
      - hand it over
      - hand it to {person}
      - hand over
      - hand over the object
      - give it to {person}
      - deliver it to {person}
      - hand it
      - pass the object

  - name: open
    verb: Open
    description: Open a container or door here (the fridge, a cabinet).
    eus: open
    robot: open
    params:
      - {name: target, kind: text, required: false}
    phrases:
      - open {target}
      - open it
      - open the door of {target}

  - name: close
    verb: Close
    description: Close a container or door here.
    eus: close
    robot: close
    params:
      - {name: target, kind: text, required: false}
    phrases:
      - close {target}
      - close it
      - shut {target}
      - shut it

  - name: say
    verb: Say
    description: Say something aloud to the people here, or to one person by name.
    eus: say
    robot: say
    params:
      - {name: text, kind: text}
      - {name: person, kind: person, required: false}
    phrases:
      - say {text}
      - say {text} to {person}
      - tell them {text}
      - tell {person} {text}
      - tell {person} that {text}
      - announce {text}
      - speak {text}
      - let them know {text}
      - let {person} know {text}
      - let {person} know that {text}
      - inform {person} that {text}
      - report {text}
      - tell me {text}

  - name: find
    verb: Find
    description: Look for an object where the robot is.
    eus: find
    robot: find
    params:
      - {name: object, kind: object}
    phrases:
      - find {object}
      - look for {object}
      - search for {object}
      - locate {object}
      - spot {object}
      - search {object}
      - look around for {object}

  - name: find_person
    verb: Find the person
    description: Look for a person here, by name or by how they look (clothes, pose, gesture).
    eus: find-person
    robot: find_person
    params:
      - {name: person, kind: person}
    phrases:
      - find the person {person}
      - find {person}
      - look for the person {person}
      - look for {person}
      - locate {person}
      - search for {person}
      - meet {person}
      - spot {person}

  - name: greet
    verb: Greet
    description: Greet a person in front of the robot.
    eus: greet
    robot: greet
    params:
      - {name: person, kind: person, required: false}
    phrases:
      - greet {person}
      - greet them
      - say hello to {person}
      - salute {person}
      - introduce yourself to {person}
      - welcome {person}

  - name: answer
    verb: Answer
    description: Listen to a question from the person here and answer it.
    eus: answer
    robot: answer
    params:
      - {name: question, kind: text, required: false}
    phrases:
      - answer {question}
      - answer the question
      - answer a question
      - answer their question
      - reply to {question}
      - respond to {question}

  - name: observe
    verb: Observe
    description: Look at something here and tell what it is (the largest snack, a person's pose).
    eus: observe
    robot: observe
    params:
      - {name: object, kind: object}
    phrases:
      - observe {object}
      - describe {object}
      - identify {object}
      - look at {object}
      - check {object}
      - inspect {object}
      - find out {object}
      - determine {object}
      - tell me {object}

  - name: count
    verb: Count
    description: Count the objects or people of a kind here.
    eus: count
    robot: count
    params:
      - {name: object, kind: object}
    phrases:
      - count {object}
      - count the number of {object}
      - count how many {object} there are
      - count how many {object}
      - find out how many {object} there are
      - tell me how many {object} there are
      - how many {object} are there

  - name: follow
    verb: Follow
    description: Follow a person, to a place if one is given.
    eus: follow
    robot: follow
    params:
      - {name: person, kind: person, required: false}
      - {name: place, kind: place, required: false}
    phrases:
      - follow
      - follow me
      - follow {person}
      - follow {person} to {place}
      - follow them
      - come with me
      - come along
      - go along with {person}
      - go with {person}
      - follow them to {place}
      - follow {person} into {place}
      - go after {person}
      - accompany {person}

  - name: guide
    verb: Guide
    description: Lead a person to a place.
    eus: guide
    robot: guide
    params:
      - {name: person, kind: person, required: false}
      - {name: place, kind: place}
    phrases:
      - guide {person} to {place}
      - guide them to {place}
      - lead {person} to {place}
      - lead them to {place}
      - escort {person} to {place}
      - escort them to {place}
      - show {person} the way to {place}
      - show them the way to {place}
      - take {person} to {place}
      - take them to {place}
      - accompany {person} to {place}
      - bring {person} to {place}

  - name: bring
    verb: Bring
    description: Fetch an object here and carry it to a place (or to the person who asked).
    eus: bring
    robot: bring
    planner: false     # a compound: the planner writes pick, go to, pass; the compiler still maps it
    params:
      - {name: object, kind: object}
      - {name: place, kind: place, required: false}
    phrases:
      - bring {object}
      - bring {object} to {place}
      - bring me {object}
      - get me {object}
      - fetch me {object}
      - take me {object}
      - bring {object} here
      - give me {object}
      - carry {object} near {place}
      - bring {object} near {place}
      - move {object} to {place}
      - bring {object} into {place}
      - bring {object} in {place}
      - take {object} into {place}
      - carry {object} into {place}
      - carry {object} in {place}
      - carry {object} to {place}
      - take {object} to {place}
      - deliver {object} to {place}
      - fetch {object} to {place}
      - get {object} to {place}
