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
      - collect {object}
      - retrieve {object}

  - name: place
    verb: Place
    description: Put the held object down on a surface here.
    eus: place
    robot: place
    params:
      - {name: target, kind: text, required: false}
    phrases:
      - place it
      - place it on {target}
      - place {target}
      - put it down
      - put it on {target}
      - put it down on {target}
      - set it down
      - set it on {target}
      - leave it on {target}
      - drop it off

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
    description: Say something aloud to the people here.
    eus: say
    robot: say
    params:
      - {name: text, kind: text}
    phrases:
      - say {text}
      - tell them {text}
      - announce {text}
      - speak {text}
      - let them know {text}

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
