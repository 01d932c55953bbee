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
      - go {place}
      - come {place}
      - head towards {place}
      - head for {place}
      - make your way to {place}
      - find your way to {place}
      - walk into {place}
      - walk over to {place}
      - run to {place}
      - hurry to {place}
      - go up to {place}
      - go down to {place}
      - get over to {place}
      - step into {place}
      - move over to {place}
      - go round to {place}
      - travel to {place}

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
          present: placement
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
      - remove {object}
      - take away {object}
      - pick out {object}
      - lift {object}
      - lift up {object}
      - get hold of {object}
      - take hold of {object}
      - grab hold of {object}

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
      - put down {object}
      - set down {object}
      - lay down {object}
      - put {object} down
      - set {object} down
      - drop it
      - drop {object}
      - let go of {object}
      - let go of it
      - let go
      - lay {object} on {target}
      - set {object} on {target}
      - place {object} at {target}
      - put {object} at {target}
      - place {object} next to {target}
      - put {object} next to {target}
      - place {object} near {target}
      - put {object} near {target}
      - put {object} back on {target}
      - put {object} back in {target}
      - put it back
      - stand {object} on {target}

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
      - give it
      - give it over
      - give it back
      - hand it back
      - give it back to {person}
      - hand it back to {person}
      - pass it on to {person}
      - hand it over to {person}
      - give the object to {person}
      - hand the object to {person}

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
      - open up {target}
      - pull open {target}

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
      - lower {target}
      - pull down {target}
      - seal {target}
      - push {target} shut
      - pull {target} shut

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
      - remind {person} that {text}
      - notify {person} that {text}
      - tell everyone {text}
      - tell everybody {text}
      - say out loud {text}
      - give {person} the message {text}
      - pass on the message {text}
      - let everyone know {text}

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
      - try to find {object}
      - hunt for {object}
      - seek {object}
      - track down {object}
      - search around for {object}
      - check where {object} is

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
      - watch {object}
      - examine {object}
      - take a look at {object}
      - have a look at {object}
      - look over {object}
      - check on {object}
      - see if {object}
      - see whether {object}
      - check if {object}
      - check whether {object}
      - find out if {object}
      - find out whether {object}
      - look closely at {object}
      - study {object}
      - scan {object}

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
      - come along
      - go along with {person}
      - go with {person}
      - follow them to {place}
      - follow {person} into {place}
      - go after {person}
      - accompany {person}
      - come with me to {place}
      - follow me to {place}
      - walk with me
      - walk with me to {place}
      - walk with {person}
      - keep up with {person}
      - stay with {person}
      - stay behind {person}
      - walk behind {person}
      - go along with {person} to {place}
      - tag along
      - come along with me
      - come along to {place}
      - come with me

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
      - accompany {person} to {place}
      - bring {person} to {place}
      - walk {person} to {place}
      - walk them to {place}
      - direct {person} to {place}
      - usher {person} to {place}
      - conduct {person} to {place}
      - help {person} get to {place}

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
      - pass me {object}
      - hand me {object}
      - carry me {object}
      - grab me {object}
      - fetch {object} for me
      - get {object} for me
      - bring {object} for me
      - bring back {object}
      - bring {object} back
      - bring {object} back to {place}
      - bring {object} over
      - bring over {object}
      - bring {object} over to {place}
      - carry {object} over to {place}
      - bring {object} up to {place}
      - bring {object} down to {place}
      - return {object} to {place}
