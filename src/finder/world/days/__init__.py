"""Days and tasks: a household over several visits, task chains and object questions over a day."""
