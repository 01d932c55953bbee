# Built-in few-shot examples for the local planner (errandbot.planner.prompt).
# Written for errandbot; deliberately not taken from the benchmark corpora. Each plan does only
# what the errand asks: one action per step, @variables@ kept verbatim, @user@ = who asked.
examples:
  - instruction: Go to the kitchen and give me @cup@.
    steps: [Go to the kitchen, Pick @cup@, Go to the @user@, Pass]
  - instruction: Go to the bakery and buy @bread@.
    steps: [Go to the bakery, Buy @bread@]
  - instruction: Go to my office and say good morning.
    steps: [Go to my office, Say good morning]
  - instruction: Bring me @book@ from the shelf.
    steps: [Go to the shelf, Pick @book@, Go to the @user@, Pass]
  - instruction: Buy @coffee@ at the cafe and bring it to me.
    steps: [Go to the cafe, Buy @coffee@, Go to the @user@, Pass]
  - instruction: Take @tool@ from the workshop and put it on the table.
    steps: [Go to the workshop, Pick @tool@, Go to the table, Place]
  - instruction: Go to the cupboard, open it and take out @plate@.
    steps: [Go to the cupboard, Open the cupboard, Pick @plate@]
  - instruction: Find @visitor@ at the entrance and say welcome.
    steps: [Go to the entrance, Find @visitor@, Say welcome]
  - instruction: Close the door of the storage room.
    steps: [Go to the storage room, Close the door]
  - instruction: Go to the printer and pick up @paper@.
    steps: [Go to the printer, Pick @paper@]
  - instruction: Go to the locker and give me @key@.
    steps: [Go to the locker, Pick @key@, Go to the @user@, Pass]
  - instruction: Go to the lobby and find @guest@.
    steps: [Go to the lobby, Find @guest@]

# Shown only when the person corrects a plan (PlanRequest.correction).
corrections:
  - instruction: Go to the shelf and give me @book@.
    previous: [Go to the shelf, Pick @book@, Go to the @user@, Pass]
    correction: no, bring it to the library
    steps: [Go to the shelf, Pick @book@, Go to the library, Place]
  - instruction: Go to the kitchen and give me @cup@.
    previous: [Go to the kitchen, Pick @cup@, Go to the @user@, Pass]
    correction: no, put it on the table in the lab
    steps: [Go to the kitchen, Pick @cup@, Go to the lab, Place]
  - instruction: Go to the locker and give me @key@.
    previous: [Go to the locker, Pick @key@, Go to the @user@, Pass]
    correction: no, get it from the office
    steps: [Go to the office, Pick @key@, Go to the @user@, Pass]
  - instruction: Go to the bakery and buy @bread@.
    previous: [Go to the bakery, Buy @bread@]
    correction: bring it to me afterwards
    steps: [Go to the bakery, Buy @bread@, Go to the @user@, Pass]

# Shown only when the previous attempt was rejected (PlanRequest.feedback).
repairs:
  - instruction: Bring me @book@ from the shelf.
    previous: [Go to the shelf, Pick the shelf, Go to the @user@, Pass]
    feedback: ["step 2 'Pick the shelf': the object to pick must be @book@"]
    steps: [Go to the shelf, Pick @book@, Go to the @user@, Pass]
